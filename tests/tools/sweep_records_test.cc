// The sweep's episode log read back: duplicates dropped, corrupt lines named by file and line,
// records of another configuration refused.
#include "tools/sweep_records.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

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

// Two axes, two values each: the configurations with the second value of the last axis are
// compared, seed by seed, with those of its first value and the same first axis.
TEST(SweepSummary, EachConfigurationIsPairedWithTheFirstValueOfTheLastAxis) {
  SweepSpec s;
  s.file = "s.yaml";
  s.axes = {"world.rocks.k", "nav.perception"};
  for (int id = 0; id < 4; ++id)
    s.configs.push_back({id,
                         "base.yaml",
                         {{"world.rocks.k", id < 2 ? "0.02" : "0.05"},
                          {"nav.perception", id % 2 ? "oracle" : "vision"}},
                         "h"});
  for (int seed = 0; seed < 8; ++seed) s.seeds.push_back(seed);
  std::vector<nlohmann::json> records;
  const auto add = [&records](int config, int seed, bool ok) {
    records.push_back(
        {{"index", config * 8 + seed},
         {"config", config},
         {"seed", seed},
         {"outcome", ok ? "success" : "collision"},
         {"metrics", {{"distance_m", 1.0}, {"speed_m_per_h", 2.0}, {"path_ratio", 1.0}}}});
  };
  for (int seed = 0; seed < 8; ++seed) {
    add(0, seed, seed >= 5);      // vision, k = 0.02: seeds 5, 6, 7
    add(1, seed, seed != 5);      // oracle: wins 0-4, loses 5
    add(2, seed, seed % 2 == 0);  // vision, k = 0.05
    add(3, seed, seed % 2 == 0);  // oracle, the same seeds
  }
  const std::vector<PairedComparison> pc = paired_comparisons(s, records);
  ASSERT_EQ(pc.size(), 4u);
  EXPECT_EQ(pc[0].base, -1);
  EXPECT_EQ(pc[2].base, -1) << "another k: a base of its own";
  EXPECT_EQ(pc[1].base, 0);
  EXPECT_EQ(pc[1].seeds, 8);
  EXPECT_EQ(pc[1].won, (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_EQ(pc[1].lost, (std::vector<int>{5}));
  EXPECT_NEAR(pc[1].p, 2 * 7.0 / 64, 1e-12) << "P(at most 1 of 6 | 1/2), both tails";
  EXPECT_EQ(pc[3].base, 2);
  EXPECT_TRUE(pc[3].won.empty() && pc[3].lost.empty());
  EXPECT_EQ(pc[3].p, 1.0);

  const std::string csv = summary_csv(s, records);
  EXPECT_NE(csv.find(",paired_with,paired_seeds,seeds_won,seeds_lost,paired_p\n"),
            std::string::npos)
      << csv;
  EXPECT_NE(csv.find(",0,8,5,1,0.2188\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",,,,,\n"), std::string::npos) << "a base has no comparison: " << csv;
  const std::string table = summary_table(s, records);
  EXPECT_NE(table.find("cfg 1 against 0, 8 seeds: won 5 (0 1 2 3 4), lost 1 (5), p = 0.22"),
            std::string::npos)
      << table;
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
