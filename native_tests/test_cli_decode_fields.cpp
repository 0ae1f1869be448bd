// `rigstream decode --fields LIST` (tools/cli/cmd_decode.cpp): only the listed fields are decoded
// (fewer values counted), the JSON is still checked whole, and a bad list is a usage error.
#include <catch2/catch.hpp>

#include <random>
#include <string>

#include "support/cli_run.h"
#include "support/segment_builder.h"

using rigstream_test::CliResult;
using rigstream_test::CliTempDir;
using rigstream_test::cli_write_file;
using rigstream_test::run_cli;

TEST_CASE("decode --fields counts only the fields decoded; bad lists are usage errors", "[cli]") {
  CliTempDir dir;
  segtest::SeedExample example;
  cli_write_file(dir.file("seg.json"), example.json());
  const CliResult full = run_cli(dir, {"decode", dir.file("seg.json")});
  INFO(full.err);
  REQUIRE(full.status == 0);
  CHECK(full.out.find(" 5570 values ") != std::string::npos);  // 2870 + 2490 + 210
  const CliResult loc = run_cli(dir, {"decode", "--fields", "loc", dir.file("seg.json")});
  INFO(loc.err);
  REQUIRE(loc.status == 0);
  CHECK(loc.out.find(" 258 values ") != std::string::npos);  // 90 + 78 + 90
  const CliResult two = run_cli(dir, {"decode", "--fields=loc,boneLen", dir.file("seg.json")});
  REQUIRE(two.status == 0);
  CHECK(two.out.find(" 298 values ") != std::string::npos);  // + 20 + 20

  example.player1.set("numRot", "\"20\"");
  cli_write_file(dir.file("bad.json"), example.json());
  const CliResult bad = run_cli(dir, {"decode", "--fields", "loc", dir.file("bad.json")});
  CHECK(bad.status == 1);
  CHECK(bad.err.find("rigs[0].numRot") != std::string::npos);
  for (const char* list : {"", "loc,", "rot", "loc,,boneRot"}) {
    const CliResult usage = run_cli(dir, {"decode", "--fields", list, dir.file("seg.json")});
    INFO(list);
    CHECK(usage.status == 2);
    CHECK(usage.err.find("--fields takes") != std::string::npos);
  }
}
