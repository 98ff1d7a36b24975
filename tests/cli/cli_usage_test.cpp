// The endoswarm executable's usage contract: --version, --help, and status 2
// with a one-line message for an unknown subcommand or flag.
#include <gtest/gtest.h>

#include "cli/run_process.hpp"

namespace {

TEST(CliUsage, VersionPrintsNameAndVersion) {
  const auto r = endoswarm::test::run_process({ENDOSWARM_EXE, "--version"});
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(r.out.rfind("endoswarm ", 0), 0u) << r.out;
}

TEST(CliUsage, HelpListsSubcommands) {
  const auto r = endoswarm::test::run_process({ENDOSWARM_EXE, "--help"});
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("Subcommands"), std::string::npos) << r.out;
}

TEST(CliUsage, UnknownSubcommandExitsTwoWithOneLine) {
  const auto r = endoswarm::test::run_process({ENDOSWARM_EXE, "frobnicate"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("frobnicate"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST(CliUsage, UnknownFlagExitsTwo) {
  const auto r = endoswarm::test::run_process({ENDOSWARM_EXE, "--no-such-flag"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--no-such-flag"), std::string::npos) << r.err;
}

TEST(CliUsage, ACorsOriginThatIsNoOriginExitsTwo) {
  for (const char* origin : {"*", "lab.example", "http://lab.example/app", "http://", "ftp://x"}) {
    const auto r = endoswarm::test::run_process(
        {ENDOSWARM_EXE, "serve", "--db", "/nonexistent/db.sqlite", "--cors-origin", origin});
    EXPECT_EQ(r.status, 2) << origin;
    EXPECT_NE(r.err.find("--cors-origin"), std::string::npos) << origin << ": " << r.err;
  }
}

}  // namespace
