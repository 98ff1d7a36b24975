// One reading of the bearer token for the API and /ws (issue 21): the scheme in
// any case, as RFC 9110 and RFC 6750 allow, and every other shape refused.
#include "service/bearer.hpp"

#include <gtest/gtest.h>

#include <string>

#include "service/ws_session.hpp"

namespace endoswarm::service::testing {
namespace {

TEST(Bearer, TheSchemeMatchesInAnyCaseAndTheTokenIsWhatFollows) {
  for (const char* header : {"Bearer s3cret", "bearer s3cret", "BEARER s3cret", "bEaReR  s3cret "})
    EXPECT_EQ(bearer_token(header), std::optional<std::string_view>("s3cret")) << header;
}

TEST(Bearer, AnotherSchemeOrNoTokenIsNoBearerToken) {
  for (const char* header : {"", "Bearer", "Bearer ", "Bearer   ", "Basic czNjcmV0", "Bearers3cret",
                             "Bearer_s3cret", "Token s3cret"})
    EXPECT_FALSE(bearer_token(header)) << "'" << header << "'";
}

TEST(Bearer, CheckSaysMissingWrongOrOk) {
  EXPECT_EQ(check_bearer(std::nullopt, ""), BearerCheck::ok) << "no token configured";
  EXPECT_EQ(check_bearer("anything", ""), BearerCheck::ok);
  EXPECT_EQ(check_bearer(std::nullopt, "s3cret"), BearerCheck::missing);
  EXPECT_EQ(check_bearer("", "s3cret"), BearerCheck::missing);
  EXPECT_EQ(check_bearer("s3cre", "s3cret"), BearerCheck::wrong);
  EXPECT_EQ(check_bearer("s3cret!", "s3cret"), BearerCheck::wrong);
  EXPECT_EQ(check_bearer("S3CRET", "s3cret"), BearerCheck::wrong) << "the token itself is exact";
  EXPECT_EQ(check_bearer("s3cret", "s3cret"), BearerCheck::ok);
}

// The /ws handshake reads the header as the API does: a lower-case scheme
// (refused there before) is accepted, ?token= still works, a wrong one is 403.
TEST(Bearer, TheLiveHandshakeAcceptsTheSchemeInAnyCase) {
  LiveSessionOptions options;
  options.token = "s3cret";
  const auto local =
      boost::asio::ip::tcp::endpoint(boost::asio::ip::make_address("127.0.0.1"), 8080);
  const auto handshake = [&](const std::string& target, const char* authorization) {
    http::request<http::string_body> request(http::verb::get, target, 11);
    if (authorization) request.set(http::field::authorization, authorization);
    std::string reason;
    return check_live_handshake(request, options, local, reason);
  };
  EXPECT_EQ(handshake("/ws", "bearer s3cret"), 0);
  EXPECT_EQ(handshake("/ws", "Bearer s3cret"), 0);
  EXPECT_EQ(handshake("/ws?token=s3cret", nullptr), 0);
  EXPECT_EQ(handshake("/ws", nullptr), 401);
  EXPECT_EQ(handshake("/ws", "Bearer wrong"), 403);
  EXPECT_EQ(handshake("/ws?token=wrong", nullptr), 403);
}

}  // namespace
}  // namespace endoswarm::service::testing
