// The bearer token of a request (RFC 6750): one reading of the Authorization
// header and one constant-time comparison, for the REST API (Api) and the live
// WebSocket's handshake (ws_session) alike.
#pragma once

#include <optional>
#include <string_view>

namespace endoswarm::service {

/// The token of an `Authorization: Bearer <token>` value. The scheme matches
/// in any case (RFC 9110 section 11.1: the auth-scheme is case-insensitive;
/// RFC 6750 section 2.1); nullopt for another scheme or no token.
std::optional<std::string_view> bearer_token(std::string_view authorization);

/// Whether `presented` equals `expected`, in time that does not depend on
/// where they differ.
bool same_secret(std::string_view presented, std::string_view expected);

enum class BearerCheck {
  ok,       // the token is right, or the server has none
  missing,  // none was presented: 401
  wrong,    // 403
};

/// A presented token (nullopt: none was sent) against the server's `token`
/// (empty: no authentication).
BearerCheck check_bearer(std::optional<std::string_view> presented, std::string_view token);

}  // namespace endoswarm::service
