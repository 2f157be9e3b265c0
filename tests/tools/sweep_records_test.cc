// The sweep's episode log read back: duplicates dropped, corrupt lines named by file and line,
// records of another configuration refused.
#include "tools/sweep_records.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "tools/input_error.h"

namespace roverloop {
namespace {

namespace fs = std::filesystem;

// one configuration, seeds 0..2
SweepSpec spec() {
  SweepSpec s;
  s.file = "s.yaml";
  s.configs = {{0, "base.yaml", {{"nav.avoid.ttc_threshold_s", "3"}}, "abc123"}};
  s.seeds = {0, 1, 2};
  s.axes = {"nav.avoid.ttc_threshold_s"};
  return s;
}

std::string record(int seed, const std::string& outcome = "success",
                   const std::string& hash = "abc123") {
  SweepEpisode e{seed, 0, seed};
  return nlohmann::json(
             {{"index", e.index},
              {"key", e.key()},
              {"config", 0},
              {"seed", seed},
              {"outcome", outcome},
              {"config_hash", hash},
              {"metrics", {{"distance_m", 1.0}, {"speed_m_per_h", 2.0}, {"path_ratio", 1.0}}}})
             .dump() +
         "\n";
}

std::string error_of(const std::string& text) {
  try {
    check_episode_log(spec(), parse_episode_log(text, "episodes.jsonl"), "episodes.jsonl");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(EpisodeLog, ADuplicatedLineCountsOnce) {
  const EpisodeLog log =
      parse_episode_log(record(0) + record(1) + record(1) + record(2, "collision"), "e.jsonl");
  EXPECT_EQ(log.records.size(), 3u);
  EXPECT_EQ(log.duplicates, 1u);
  EXPECT_EQ(log.lines, (std::vector<size_t>{1, 2, 4}));
  const std::string csv = summary_csv(spec(), log.records);
  // 3 episodes, 2 successes: 0.6667 (with 4 it would read 0.7500)
  EXPECT_NE(csv.find(",3,0.6667,"), std::string::npos) << csv;
}

nlohmann::json outcome(int config, int seed, const std::string& outcome, int index) {
  nlohmann::json j = {{"index", index}, {"config", config}, {"seed", seed}, {"outcome", outcome}};
  if (outcome != "crash")  // a process that died ran no simulation to an outcome
    j["metrics"] = {{"distance_m", 1.0}, {"speed_m_per_h", 2.0}, {"path_ratio", 1.0}};
  return j;
}

// Two axes, the last with three values: each configuration is compared, seed by seed, with the
// one of the last axis's first value and the same first axis; crashed and missing seeds count
// for neither side.
TEST(SweepSummary, EachConfigurationIsPairedWithTheFirstValueOfTheLastAxis) {
  SweepSpec s;
  s.file = "s.yaml";
  s.axes = {"world.rocks.k", "nav.perception"};
  const char* perception[] = {"vision", "oracle", "paper"};
  for (int id = 0; id < 6; ++id)
    s.configs.push_back(
        {id,
         "base.yaml",
         {{"world.rocks.k", id < 3 ? "0.02" : "0.05"}, {"nav.perception", perception[id % 3]}},
         "h"});
  s.configs.push_back(
      {6, "other.yaml", {{"world.rocks.k", "0.02"}, {"nav.perception", "oracle"}}, "h"});
  for (int seed = 0; seed < 8; ++seed) s.seeds.push_back(seed);
  std::vector<nlohmann::json> records;
  const auto add = [&records](int config, int seed, const std::string& o) {
    records.push_back(outcome(config, seed, o, config * 8 + seed));
  };
  for (int seed = 0; seed < 8; ++seed) {
    add(0, seed, seed >= 5 ? "success" : "collision");  // vision, k = 0.02: seeds 5, 6, 7
    add(1, seed, seed == 6 ? "crash" : seed != 5 ? "success" : "collision");  // wins 0-4, loses 5
    if (seed < 7) add(2, seed, seed < 2 ? "success" : "timeout");             // seed 7 missing
    add(3, seed, seed % 2 ? "collision" : "success");
    add(4, seed, seed % 2 ? "collision" : "success");  // the same seeds as 3
    add(5, seed, seed % 2 ? "success" : "collision");  // the other half
    add(6, seed, "success");
  }
  const std::vector<PairedComparison> pc = paired_comparisons(s, records);
  ASSERT_EQ(pc.size(), 7u);
  EXPECT_EQ(pc[0].base, -1);
  EXPECT_EQ(pc[3].base, -1) << "another k: a base of its own";
  EXPECT_EQ(pc[6].base, -1) << "another scenario: a base of its own";
  EXPECT_EQ(pc[1].base, 0);
  EXPECT_EQ(pc[1].seeds, 7) << "seed 6 crashed in cfg 1";
  EXPECT_EQ(pc[1].won, (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_EQ(pc[1].lost, (std::vector<int>{5}));
  EXPECT_NEAR(pc[1].p, 2 * 7.0 / 64, 1e-12) << "P(at most 1 of 6 | 1/2), both tails";
  EXPECT_EQ(pc[2].base, 0) << "the first value, not the one before";
  EXPECT_EQ(pc[2].seeds, 7) << "seed 7 did not run in cfg 2";
  EXPECT_EQ(pc[2].won, (std::vector<int>{0, 1}));
  EXPECT_EQ(pc[2].lost, (std::vector<int>{5, 6}));
  EXPECT_EQ(pc[2].p, 1.0);
  EXPECT_EQ(pc[4].base, 3);
  EXPECT_TRUE(pc[4].won.empty() && pc[4].lost.empty());
  EXPECT_EQ(pc[4].p, 1.0);
  EXPECT_EQ(pc[5].base, 3);
  EXPECT_EQ(pc[5].won.size(), 4u);
  EXPECT_EQ(pc[5].lost.size(), 4u);

  const std::string csv = summary_csv(s, records);
  std::istringstream lines(csv);
  std::string header, row;
  std::getline(lines, header);
  EXPECT_NE(header.find(",paired_with,paired_seeds,seeds_won,seeds_lost,paired_p"),
            std::string::npos)
      << header;
  const auto commas = [](const std::string& t) { return std::count(t.begin(), t.end(), ','); };
  std::vector<std::string> rows;
  while (std::getline(lines, row)) {
    EXPECT_EQ(commas(row), commas(header)) << row;
    rows.push_back(row);
  }
  ASSERT_EQ(rows.size(), 7u);
  EXPECT_TRUE(rows[1].ends_with(",0,7,5,1,0.2188")) << rows[1];
  EXPECT_TRUE(rows[0].ends_with(",,,,,")) << "a base has no comparison: " << rows[0];
  const std::string table = summary_table(s, records);
  EXPECT_NE(table.find("cfg 1 against 0, 7 seeds: won 5 (0 1 2 3 4), lost 1 (5), p = 0.22"),
            std::string::npos)
      << table;
}

TEST(SweepSummary, AZipGroupIsOneAxis) {
  SweepSpec s;
  s.file = "s.yaml";
  s.axes = {"a", "b", "c"};  // grid a, then zip {b, c}
  s.last_group = 2;
  s.configs = {{0, "base.yaml", {{"a", "1"}, {"b", "x"}, {"c", "u"}}, "h"},
               {1, "base.yaml", {{"a", "1"}, {"b", "y"}, {"c", "v"}}, "h"},
               {2, "base.yaml", {{"a", "2"}, {"b", "x"}, {"c", "u"}}, "h"},
               {3, "base.yaml", {{"a", "2"}, {"b", "y"}, {"c", "v"}}, "h"}};
  s.seeds = {0};
  std::vector<nlohmann::json> records;
  for (int c = 0; c < 4; ++c) records.push_back(outcome(c, 0, c % 2 ? "success" : "stuck", c));
  const std::vector<PairedComparison> pc = paired_comparisons(s, records);
  EXPECT_EQ(pc[1].base, 0);
  EXPECT_EQ(pc[3].base, 2);
  EXPECT_EQ(pc[3].won, (std::vector<int>{0}));
  EXPECT_NE(summary_table(s, records).find("with the first b + c "), std::string::npos);
}

TEST(EpisodeLog, ATornLastLineIsCutAndACorruptLineIsNamedByFileAndLine) {
  const std::string torn = "{\"index\": 1, \"ke";
  const EpisodeLog log = parse_episode_log(record(0) + torn, "e.jsonl");
  EXPECT_EQ(log.records.size(), 1u);
  EXPECT_EQ(log.torn_bytes, torn.size());

  std::string e = error_of(record(0) + "garbage\n" + record(2));
  EXPECT_NE(e.find("episodes.jsonl:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("delete this line"), std::string::npos) << e;
  e = error_of(record(0) + "{\"key\": \"c0000-s0001\"}\n");
  EXPECT_NE(e.find("episodes.jsonl:2:"), std::string::npos) << e;
  std::string bad_metrics = record(1);
  bad_metrics.replace(bad_metrics.find("1.0"), 3, "\"x\"");
  e = error_of(record(0) + bad_metrics);
  EXPECT_NE(e.find("episodes.jsonl:2:"), std::string::npos) << e;
}

TEST(EpisodeLog, ARecordOfAnotherConfigurationOrSweepIsRefused) {
  EXPECT_EQ(error_of(record(0) + record(1)), "");
  std::string e = error_of(record(0) + record(1, "success", "fff999"));
  EXPECT_NE(e.find("episodes.jsonl:2: episode c0000-s0001 ran with another configuration"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("base.yaml"), std::string::npos) << e;
  e = error_of(record(7));  // seed 7 is not in this sweep
  EXPECT_NE(e.find("another sweep"), std::string::npos) << e;
}

TEST(EpisodeLog, RepairRewritesTheFileWithoutDuplicatesOrTheTornLine) {
  const fs::path d = fs::path(testing::TempDir()) / "roverloop_episode_log";
  fs::remove_all(d);
  fs::create_directories(d);
  std::ofstream(d / "a.jsonl") << record(0) << record(0) << record(1);
  EXPECT_EQ(read_episode_log(d / "a.jsonl", true).duplicates, 1u);
  EXPECT_EQ(read_episode_log(d / "a.jsonl", false).duplicates, 0u);
  std::ofstream(d / "b.jsonl") << record(0) << "{\"ind";
  EXPECT_EQ(read_episode_log(d / "b.jsonl", true).torn_bytes, 5u);
  EXPECT_EQ(fs::file_size(d / "b.jsonl"), record(0).size());
  EXPECT_TRUE(read_episode_log(d / "missing.jsonl", true).records.empty());
}

}  // namespace
}  // namespace roverloop
