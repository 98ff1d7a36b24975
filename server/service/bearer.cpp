#include "service/bearer.hpp"

#include <algorithm>
#include <cctype>

namespace endoswarm::service {

std::optional<std::string_view> bearer_token(std::string_view authorization) {
  constexpr std::string_view scheme = "bearer";
  if (authorization.size() <= scheme.size() + 1 || authorization[scheme.size()] != ' ')
    return std::nullopt;
  for (std::size_t i = 0; i < scheme.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(authorization[i])) != scheme[i])
      return std::nullopt;
  auto token = authorization.substr(scheme.size() + 1);
  // Spaces around the token (RFC 9110's BWS) are not part of it.
  while (!token.empty() && token.front() == ' ') token.remove_prefix(1);
  while (!token.empty() && token.back() == ' ') token.remove_suffix(1);
  if (token.empty()) return std::nullopt;
  return token;
}

bool same_secret(std::string_view presented, std::string_view expected) {
  unsigned char difference = presented.size() == expected.size() ? 0 : 1;
  const std::size_t n = std::max(presented.size(), expected.size());
  for (std::size_t i = 0; i < n; ++i) {
    const auto x = i < presented.size() ? static_cast<unsigned char>(presented[i]) : 0;
    const auto y = i < expected.size() ? static_cast<unsigned char>(expected[i]) : 0;
    difference |= static_cast<unsigned char>(x ^ y);
  }
  return difference == 0;
}

BearerCheck check_bearer(std::optional<std::string_view> presented, std::string_view token) {
  if (token.empty()) return BearerCheck::ok;
  if (!presented || presented->empty()) return BearerCheck::missing;
  return same_secret(*presented, token) ? BearerCheck::ok : BearerCheck::wrong;
}

}  // namespace endoswarm::service
