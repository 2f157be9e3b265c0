// Sweeps: Wilson intervals against known values, sweep files rejected before anything runs, and
// end to end: --jobs 1 and 2 and shards merged give one summary; kill -9 then --resume loses and
// doubles nothing; a crashing or hanging episode is recorded, the sweep completes and fails, and
// --resume runs it again.
#include "tools/sweep.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "cli.h"
#include "tools/input_error.h"

namespace fs = std::filesystem;
using roverloop::testing_cli::run;
using roverloop::testing_cli::slurp;

namespace {

const std::string kPlain = std::string(ROVERLOOP_SOURCE_DIR) + "/scenarios/open_plain.yaml";

fs::path dir(const std::string& name) {
  const fs::path d =
      fs::path(testing::TempDir()) / ("roverloop_sweep_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// 2 parameters x 3 values x 4 seeds; episodes of 2.5 s that succeed at the faster speeds
fs::path small_spec(const fs::path& d, const std::string& extra = "") {
  const fs::path p = d / "small.yaml";
  std::ofstream(p) << "name: small\nscenarios: [" << kPlain << "]\n"
                   << "grid:\n  rover.max_speed_mps: [0.1, 0.15, 0.2]\n"
                   << "  nav.avoid.ttc_threshold_s: [2, 3, 4]\n"
                   << "seeds: 0..3\n"
                   << "set: [limits.max_time_s=2.5, goal.kind=distance, goal.distance_m=0.3,\n"
                   << "      world.terrain.size_m=12, camera.shadow_map_px=0]\n"
                   << extra;
  return p;
}

// An episode launcher (sweep --launcher) that fails as told for some seeds and runs the others
// as given: "crash" dies of SIGABRT, "hang" never returns, "nospace" fails as `run` does on a full
// disk, "blowup" asks for a 500 m terrain at 2 cm (a 5 GB height map).
std::string failing_launcher(const fs::path& d, const std::map<int, std::string>& what) {
  const fs::path p = d / "launcher.sh";
  std::ofstream f(p);
  f << "#!/bin/sh\ncase \" $* \" in\n";
  for (const auto& [seed, how] : what) {
    f << "  *\" seed=" << seed << " \"*) ";
    if (how == "crash") f << "kill -ABRT $$ ;;\n";
    if (how == "hang") f << "exec sleep 100000 ;;\n";
    if (how == "nospace")
      f << "echo 'roverloop: error: out/perception.jsonl: cannot write (No space left on "
           "device)' >&2; exit 2 ;;\n";
    if (how == "blowup")
      f << "exec \"$@\" --set world.terrain.size_m=500 --set world.terrain.spacing_m=0.02 "
           "--set limits.memory_mb=1e6 ;;\n";
  }
  f << "esac\nexec \"$@\"\n";
  f.close();
  fs::permissions(p, fs::perms::owner_all);
  return " --launcher " + p.string();
}

TEST(Wilson, MatchesKnownIntervals) {
  const auto a = roverloop::wilson_interval(5, 10);
  EXPECT_NEAR(a.low, 0.2366, 1e-4);
  EXPECT_NEAR(a.high, 0.7634, 1e-4);
  const auto b = roverloop::wilson_interval(0, 10);
  EXPECT_NEAR(b.low, 0.0, 1e-12);
  EXPECT_NEAR(b.high, 0.2775, 1e-4);
  const auto c = roverloop::wilson_interval(10, 10);
  EXPECT_NEAR(c.low, 0.7225, 1e-4);
  EXPECT_NEAR(c.high, 1.0, 1e-12);
  const auto d = roverloop::wilson_interval(50, 100);
  EXPECT_NEAR(d.low, 0.4038, 1e-4);
  EXPECT_NEAR(d.high, 0.5962, 1e-4);
}

TEST(SweepSpec, BadSweepFilesAreRejectedBeforeAnythingRuns) {
  const fs::path d = dir("bad");
  auto reject = [&](const std::string& body, const std::string& expect) {
    const fs::path p = d / "s.yaml";
    std::ofstream(p) << body;
    try {
      roverloop::load_sweep(p.string());
      ADD_FAILURE() << "accepted: " << body;
    } catch (const roverloop::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
    }
  };
  const std::string head = "scenarios: [" + kPlain + "]\nseeds: 0..3\n";
  reject(head + "grid:\n  nav.avoid.ttc_treshold_s: [2, 3]\n", "ttc_treshold_s");
  reject(head + "grid: {}\n", "the grid is empty");
  reject(head + "grid:\n  nav.avoid.ttc_threshold_s: []\n", "no values");
  reject("scenarios: [" + kPlain + "]\nseeds: 5..2\ngrid:\n  nav.avoid.ttc_threshold_s: [2]\n",
         "is not a range");
  reject("scenarios: [/nonexistent.yaml]\nseeds: 0..1\ngrid:\n  nav.avoid.ttc_threshold_s: [2]\n",
         "does not load");
  reject(head + "grid:\n  nav.avoid.ttc_threshold_s: [-5]\n", "out of range");
  reject(head + "grid:\n  nav.avoid.ttc_threshold_s: [2]\nsedes: 1\n", "unknown key 'sedes'");
  // the CLI says so too and writes nothing
  std::ofstream(d / "s.yaml") << head << "grid: {}\n";
  auto [st, out] = run("sweep " + (d / "s.yaml").string() + " --out " + (d / "o").string());
  EXPECT_EQ(st, 2) << out;
  EXPECT_FALSE(fs::exists(d / "o"));
}

// A sweep knows how large its episode folders can grow, scored or not: 8 MB per simulated minute
// of perception log with vision and 80 with the oracle, and 1 MB for the rest of each folder, for
// every episode run to its limit; --plan says so.
TEST(SweepSpec, ASweepEstimatesItsEpisodeFolders) {
  const fs::path d = dir("logsize");
  const fs::path vision = small_spec(d, "score: true\n");  // 9 configurations x 4 seeds x 2.5 s
  EXPECT_NEAR(roverloop::load_sweep(vision.string()).log_mb, 36 * (2.5 / 60 * 8 + 1), 1e-9);
  EXPECT_NEAR(roverloop::load_sweep(vision.string(), {{"nav.perception=oracle"}, ""}).log_mb,
              36 * (2.5 / 60 * 80 + 1), 1e-9);
  EXPECT_NEAR(roverloop::load_sweep(small_spec(dir("logsize_unscored")).string()).log_mb,
              36 * (2.5 / 60 * 8 + 1), 1e-9)
      << "an episode keeps its perception log without the scorecard too";
  auto [st, out] = run("sweep " + vision.string() + " --plan");
  EXPECT_EQ(st, 0) << out;
  EXPECT_NE(out.find("at most about 48 MB in all"), std::string::npos) << out;
}

TEST(Sweep, JobsAndShardsGiveTheSameSummary) {
  const fs::path d = dir("same");
  const fs::path spec = small_spec(d);
  auto [st, out] = run("sweep " + spec.string() + " --plan");
  ASSERT_EQ(st, 0) << out;
  EXPECT_NE(out.find("9 configurations x 4 seeds = 36 episodes"), std::string::npos) << out;
  std::tie(st, out) = run("sweep " + spec.string() + " --jobs 1 --out " + (d / "j1").string());
  ASSERT_EQ(st, 0) << out;
  std::tie(st, out) = run("sweep " + spec.string() + " --jobs 2 --out " + (d / "j2").string());
  ASSERT_EQ(st, 0) << out;
  for (int i = 0; i < 2; ++i) {
    std::tie(st, out) = run("sweep " + spec.string() + " --jobs 2 --shard " + std::to_string(i) +
                            "/2 --out " + (d / ("shard" + std::to_string(i))).string());
    ASSERT_EQ(st, 0) << out;
  }
  std::tie(st, out) = run("sweep merge " + (d / "shard0").string() + " " + (d / "shard1").string() +
                          " --out " + (d / "merged").string());
  ASSERT_EQ(st, 0) << out;
  const std::string j1 = slurp(d / "j1" / "summary.csv");
  EXPECT_EQ(std::count(j1.begin(), j1.end(), '\n'), 10);  // header + 9 configurations
  EXPECT_NE(j1.find(",4,"), std::string::npos);
  EXPECT_EQ(slurp(d / "j2" / "summary.csv"), j1);
  EXPECT_EQ(slurp(d / "merged" / "summary.csv"), j1);
  // the outcomes are mixed, so equality means something
  EXPECT_NE(j1.find(",1.0000,"), std::string::npos) << j1;
  EXPECT_NE(j1.find(",0.0000,"), std::string::npos) << j1;
  // a shard of another sweep file is rejected
  const fs::path other = d / "other";
  fs::create_directories(other);
  std::ofstream(other / "x.yaml") << slurp(spec) << "# changed\n";
  std::tie(st, out) = run("sweep " + (other / "x.yaml").string() + " --shard 1/2 --jobs 2 --out " +
                          (d / "othershard").string());
  ASSERT_EQ(st, 0) << out;
  std::tie(st, out) = run("sweep merge " + (d / "shard0").string() + " " +
                          (d / "othershard").string() + " --out " + (d / "bad").string());
  EXPECT_EQ(st, 2) << out;
  EXPECT_NE(out.find("is a shard of another sweep (" + (other / "x.yaml").string()),
            std::string::npos)
      << out;
}

TEST(SweepSpec, CommandLineSetAndSeedsJoinTheSweepsIdentity) {
  const fs::path d = dir("cli");
  const fs::path spec = small_spec(d);
  const roverloop::SweepSpec file = roverloop::load_sweep(spec.string());
  const roverloop::SweepSpec more =
      roverloop::load_sweep(spec.string(), {{"limits.max_time_s=2"}, "1,3"});
  EXPECT_NE(more.hash, file.hash);
  EXPECT_EQ(more.set.back(), "limits.max_time_s=2") << "after the file's own set";
  EXPECT_NE(more.configs[0].hash, file.configs[0].hash) << "the override changes the scenario";
  EXPECT_EQ(more.seeds, (std::vector<int>{1, 3}));
  EXPECT_EQ(roverloop::load_sweep(spec.string(), {{}, "2..4"}).seeds, (std::vector<int>{2, 3, 4}));
  EXPECT_EQ(roverloop::load_sweep(spec.string()).hash, file.hash) << "the file's alone: unchanged";
  for (const std::string bad : {"1,,3", "1,3,", "-1", "3,3", "x", "4..2"})
    EXPECT_THROW(roverloop::load_sweep(spec.string(), {{}, bad}), roverloop::InputError) << bad;
  EXPECT_THROW(roverloop::load_sweep(spec.string(), {{"nav.avoid"}, ""}), roverloop::InputError);
  EXPECT_THROW(roverloop::load_sweep(spec.string(), {{"nav.avoid.no_such=1"}, ""}),
               roverloop::InputError);

  // record --seeds reads the same option, and refuses a bad list before it writes anything
  {
    auto [st, out] =
        run("record " + kPlain + " --seeds 1,x --frames 1 --out " + (d / "rec").string());
    EXPECT_EQ(st, 2) << out;
    EXPECT_NE(out.find("'x' is not a seed"), std::string::npos) << out;
    EXPECT_FALSE(fs::exists(d / "rec"));
  }

  // shards run with them merge into their sweep: merge reads them from the shards' sweep.json
  const std::string cli = " --seeds 1 --set limits.max_time_s=2";
  for (int i = 0; i < 2; ++i) {
    auto [st, out] = run("sweep " + spec.string() + cli + " --jobs 2 --shard " + std::to_string(i) +
                         "/2 --out " + (d / ("shard" + std::to_string(i))).string());
    ASSERT_EQ(st, 0) << out;
  }
  auto [st, out] = run("sweep merge " + (d / "shard0").string() + " " + (d / "shard1").string() +
                       " --out " + (d / "merged").string());
  ASSERT_EQ(st, 0) << out;
  std::set<int> seeds;
  int records = 0;
  std::ifstream log(d / "merged" / "episodes.jsonl");
  for (std::string line; std::getline(log, line); ++records)
    seeds.insert(nlohmann::json::parse(line)["seed"].get<int>());
  EXPECT_EQ(records, 9);  // 9 configurations x the one seed given
  EXPECT_EQ(seeds, std::set<int>{1});
  // the same folder resumed without them is another sweep
  std::tie(st, out) = run("sweep " + spec.string() + " --resume --jobs 2 --shard 0/2 --out " +
                          (d / "shard0").string());
  EXPECT_EQ(st, 2) << out;
  EXPECT_NE(out.find("holds another sweep"), std::string::npos) << out;
}

TEST(Sweep, KillNineThenResumeLosesAndDoublesNothing) {
  const fs::path d = dir("resume");
  const fs::path spec = small_spec(d);
  auto [st, out] = run("sweep " + spec.string() + " --jobs 2 --out " + (d / "full").string());
  ASSERT_EQ(st, 0) << out;
  const fs::path part = d / "part";
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string o = part.string(), s = spec.string();
    freopen("/dev/null", "w", stderr);
    freopen("/dev/null", "w", stdout);
    execl(ROVERLOOP_BINARY, ROVERLOOP_BINARY, "sweep", s.c_str(), "--jobs", "2", "--out", o.c_str(),
          nullptr);
    _exit(127);
  }
  auto lines = [&] {
    std::ifstream in(part / "episodes.jsonl");
    int n = 0;
    for (std::string l; std::getline(in, l);) ++n;
    return n;
  };
  for (int i = 0; i < 600 && lines() < 8; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  const int before = lines();
  ASSERT_GE(before, 8);
  ASSERT_LT(before, 36) << "the sweep finished before the kill; the test needs it unfinished";
  std::tie(st, out) = run("sweep " + spec.string() + " --jobs 2 --out " + part.string());
  EXPECT_EQ(st, 2) << "without --resume an unfinished sweep is not overwritten: " << out;
  std::tie(st, out) = run("sweep " + spec.string() + " --jobs 2 --resume --out " + part.string());
  ASSERT_EQ(st, 0) << out;
  EXPECT_EQ(slurp(part / "summary.csv"), slurp(d / "full" / "summary.csv"));
  std::ifstream in(part / "episodes.jsonl");
  std::set<std::string> keys;
  int n = 0;
  for (std::string l; std::getline(in, l); ++n) keys.insert(nlohmann::json::parse(l)["key"]);
  EXPECT_EQ(n, 36);
  EXPECT_EQ(keys.size(), 36u);
}

TEST(Sweep, ACrashingOrHangingEpisodeIsRecordedAndTheSweepCompletes) {
  const fs::path d = dir("isolation");
  const fs::path spec = small_spec(d, "timeout_s: 5\n");
  auto [st, out] = run("sweep " + spec.string() + " --jobs 2 --out " + (d / "o2").string() +
                       failing_launcher(d, {{1, "crash"}, {2, "hang"}}));
  EXPECT_EQ(st, 1) << "episodes that did not run to an outcome fail the sweep: " << out;
  EXPECT_NE(out.find("18 of 36 episodes did not run to an outcome (crash 9, hang 9)"),
            std::string::npos)
      << out;
  std::ifstream in(d / "o2" / "episodes.jsonl");
  int crash = 0, hang = 0, n = 0;
  for (std::string l; std::getline(in, l); ++n) {
    const nlohmann::json r = nlohmann::json::parse(l);
    if (r["seed"] == 1) {
      EXPECT_EQ(r["outcome"], "crash") << l;
      crash += r["outcome"] == "crash";
    }
    if (r["seed"] == 2) {
      EXPECT_EQ(r["outcome"], "hang") << l;
      hang += r["outcome"] == "hang";
    }
  }
  EXPECT_EQ(n, 36);
  EXPECT_EQ(crash, 9);
  EXPECT_EQ(hang, 9);
  EXPECT_NE(slurp(d / "o2" / "summary.csv").find(",0.5000,"), std::string::npos)
      << "other outcomes (crash, hang): 2 of the 4 seeds of each configuration";

  // the cause fixed (here: no failing launcher), --resume runs those 18 again and only those
  auto [st2, out2] =
      run("sweep " + spec.string() + " --jobs 2 --resume --out " + (d / "o2").string());
  EXPECT_EQ(st2, 0) << out2;
  EXPECT_NE(out2.find("18 episode(s) that did not run to an outcome run again"), std::string::npos)
      << out2;
  EXPECT_NE(out2.find("18 to run"), std::string::npos) << out2;
  std::ifstream again(d / "o2" / "episodes.jsonl");
  std::set<std::string> keys;
  for (std::string l; std::getline(again, l);) {
    const nlohmann::json r = nlohmann::json::parse(l);
    EXPECT_TRUE(r.contains("metrics")) << "every episode ran to an outcome: " << l;
    keys.insert(r["key"]);
  }
  EXPECT_EQ(keys.size(), 36u);
}

// Episodes that fail to write their outputs (a full disk): the sweep says so under its table, with
// the first episode's own message and the fix, and fails.
TEST(Sweep, EpisodesThatCannotWriteAreNamedAndFailTheSweep) {
  const fs::path d = dir("unwritable");
  const fs::path spec = small_spec(d);
  auto [st, out] = run("sweep " + spec.string() + " --jobs 2 --out " + (d / "o").string() +
                       failing_launcher(d, {{2, "nospace"}}));
  EXPECT_EQ(st, 1) << out;
  EXPECT_NE(out.find("9 of 36 episodes did not run to an outcome (error 9)"), std::string::npos)
      << out;
  EXPECT_NE(out.find("c0000-s0002: roverloop: error: out/perception.jsonl: cannot write (No space "
                     "left on device)"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("with --resume: it runs them again"), std::string::npos) << out;
}

TEST(Sweep, AnEpisodeThatBlowsUpItsMemoryIsRecordedAsOutOfMemory) {
  const fs::path d = dir("memory");
  const fs::path spec = small_spec(d);
  auto [st, out] = run("sweep " + spec.string() + " --jobs 2 --memory-limit-mb 1024 --out " +
                       (d / "o").string() + failing_launcher(d, {{3, "blowup"}}));
  EXPECT_EQ(st, 1) << "out-of-memory episodes fail the sweep: " << out;
  std::ifstream in(d / "o" / "episodes.jsonl");
  int oom = 0, n = 0;
  for (std::string l; std::getline(in, l); ++n) {
    const nlohmann::json r = nlohmann::json::parse(l);
    if (r["seed"] == 3) {
      EXPECT_EQ(r["outcome"], "out_of_memory") << l;
      oom += r["outcome"] == "out_of_memory";
    } else {
      EXPECT_NE(r["outcome"], "out_of_memory") << "the limit leaves normal episodes alone: " << l;
    }
  }
  EXPECT_EQ(n, 36);
  EXPECT_EQ(oom, 9);
}

// `roverloop` forks its episodes without exec; ROVERLOOP_EPISODE_EXEC=1 makes it exec each one.
// The configurations of one world share its baked light, unless --no-bake-cache. Forked episodes
// that share the light and exec'd ones that bake their own are the same bit for bit.
TEST(Sweep, ForkedEpisodesAreTheExecdEpisodesBitForBit) {
  const fs::path d = dir("fork");
  const fs::path spec = d / "fork.yaml";
  std::ofstream(spec) << "name: fork\nscenarios: [" << kPlain << "]\n"
                      << "grid:\n  rover.max_speed_mps: [0.1, 0.2]\n"
                      << "  nav.avoid.ttc_threshold_s: [2, 4]\n"
                      << "seeds: 0..1\n"
                      << "set: [limits.max_time_s=2.5, goal.kind=distance, goal.distance_m=0.3,\n"
                      << "      world.terrain.size_m=12, camera.shadow_map_px=0]\n";
  auto [st, out] = run("sweep " + spec.string() + " --jobs 2 --out " + (d / "fork").string());
  ASSERT_EQ(st, 0) << out;
  setenv("ROVERLOOP_EPISODE_EXEC", "1", 1);
  std::tie(st, out) =
      run("sweep " + spec.string() + " --jobs 2 --no-bake-cache --out " + (d / "exec").string());
  unsetenv("ROVERLOOP_EPISODE_EXEC");
  ASSERT_EQ(st, 0) << out;
  EXPECT_EQ(slurp(d / "fork" / "summary.csv"), slurp(d / "exec" / "summary.csv"));
  EXPECT_FALSE(fs::exists(d / "fork" / "bake-cache"));  // removed at the end
  int episodes = 0, cached = 0, exec_cached = 0;
  for (const auto& e : fs::directory_iterator(d / "fork" / "episodes")) {
    const fs::path other = d / "exec" / "episodes" / e.path().filename();
    cached +=
        nlohmann::json::parse(slurp(e.path() / "summary.json"))["timing"]["light_cached"] == true;
    exec_cached +=
        nlohmann::json::parse(slurp(other / "summary.json"))["timing"]["light_cached"] == true;
    for (const char* f : {"trajectory.csv", "perception.jsonl"}) {
      const std::string a = slurp(e.path() / f);
      ASSERT_FALSE(a.empty()) << e.path() / f;
      EXPECT_EQ(a, slurp(other / f)) << e.path() / f;
    }
    const std::string said = slurp(e.path() / "stdout.txt");  // its own lines, none of the sweep's
    EXPECT_EQ(said.find("outcome: "), said.rfind("outcome: ")) << said;
    EXPECT_EQ(said.find("sweep: "), std::string::npos) << said;
    ++episodes;
  }
  EXPECT_EQ(episodes, 8);
  // each seed's first configuration bakes its world's light and the other three load it (unless
  // a bake took longer than a whole other episode)
  EXPECT_GE(cached, 4);
  EXPECT_EQ(exec_cached, 0);
}

TEST(Sweep, AForkedEpisodeThatBlowsUpItsMemoryIsRecordedAsOutOfMemory) {
  const fs::path d = dir("fork_memory");
  const fs::path spec = d / "oom.yaml";
  std::ofstream(spec) << "name: oom\nscenarios: [" << kPlain << "]\n"
                      << "grid:\n  rover.max_speed_mps: [0.2]\n"
                      << "zip:\n  - world.terrain.size_m: [12, 500]\n"
                      << "    world.terrain.spacing_m: [0.1, 0.02]\n"
                      << "seeds: 0..1\n"
                      << "set: [limits.max_time_s=2.5, goal.kind=distance, goal.distance_m=0.3,\n"
                      << "      camera.shadow_map_px=0, limits.memory_mb=1e6]\n";
  auto [st, out] = run("sweep " + spec.string() + " --jobs 2 --memory-limit-mb 1024 --out " +
                       (d / "o").string());
  EXPECT_EQ(st, 1) << "out-of-memory episodes fail the sweep: " << out;
  std::ifstream in(d / "o" / "episodes.jsonl");
  int oom = 0, n = 0;
  for (std::string l; std::getline(in, l); ++n) {
    const nlohmann::json r = nlohmann::json::parse(l);
    EXPECT_EQ(r["outcome"] == "out_of_memory", r["config"] == 1) << l;
    oom += r["outcome"] == "out_of_memory";
  }
  EXPECT_EQ(n, 4);
  EXPECT_EQ(oom, 2);
}

// Results are keyed by the configuration they ran with: another sweep file's grid or an edited
// base scenario is refused on --resume, a duplicated line counts once, a corrupt one is named.
TEST(Sweep, ResumeChecksEveryRecordAgainstTheSweepAsItIsNow) {
  const fs::path d = dir("integrity");
  const fs::path base = d / "base.yaml";
  std::ofstream(base) << "base: " << kPlain << "\n";  // the open plain, as a file of its own
  auto spec_with = [&](const std::string& name, const std::string& values) {
    const fs::path p = d / (name + ".yaml");
    std::ofstream(p) << "name: " << name << "\nscenarios: [base.yaml]\n"
                     << "grid:\n  rover.max_speed_mps: " << values << "\nseeds: 0..1\n"
                     << "set: [limits.max_time_s=1, world.terrain.size_m=12, "
                     << "camera.shadow_map_px=0]\n";
    return p;
  };
  const fs::path a = spec_with("a", "[0.1, 0.2]"), b = spec_with("b", "[0.15, 0.25]");
  const fs::path out = d / "out", log = out / "episodes.jsonl";
  auto [st, text] = run("sweep " + a.string() + " --jobs 2 --out " + out.string());
  ASSERT_EQ(st, 0) << text;
  const std::string good = slurp(log), summary = slurp(out / "summary.csv");

  // another sweep file's parameters under the same keys, with sweep.json gone
  fs::remove(out / "sweep.json");
  std::tie(st, text) = run("sweep " + b.string() + " --resume --out " + out.string());
  EXPECT_EQ(st, 2) << text;
  EXPECT_NE(text.find("ran with another configuration"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(out / "sweep.json")) << "the folder is not relabelled";

  // the base scenario edited since
  { std::ofstream(base, std::ios::app) << "camera: {fps: 5}\n"; }
  std::tie(st, text) = run("sweep " + a.string() + " --resume --out " + out.string());
  EXPECT_EQ(st, 2) << text;
  EXPECT_NE(text.find("base.yaml"), std::string::npos) << text;
  std::ofstream(base) << "base: " << kPlain << "\n";

  // a duplicated line: dropped, the summary as before
  const std::string first = good.substr(0, good.find('\n') + 1);
  std::ofstream(log) << first << good;
  std::tie(st, text) = run("sweep " + a.string() + " --resume --out " + out.string());
  EXPECT_EQ(st, 0) << text;
  EXPECT_NE(text.find("1 duplicated record(s) dropped"), std::string::npos) << text;
  EXPECT_EQ(slurp(out / "summary.csv"), summary);
  EXPECT_EQ(slurp(log), good);

  // a corrupt line in the middle: named by file and line, nothing run or rewritten
  std::ofstream(log) << first << "not json\n" << good.substr(first.size());
  std::tie(st, text) = run("sweep " + a.string() + " --resume --out " + out.string());
  EXPECT_EQ(st, 2) << text;
  EXPECT_NE(text.find("episodes.jsonl:2:"), std::string::npos) << text;
}

// (pid, state) of the processes whose parent is `parent`, from /proc
std::vector<std::pair<pid_t, char>> children_of(pid_t parent) {
  std::vector<std::pair<pid_t, char>> v;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream in(e.path() / "stat");
    const std::string stat((std::istreambuf_iterator<char>(in)), {});
    const size_t close = stat.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(stat.substr(close + 2));
    char state = 0;
    pid_t ppid = 0;
    rest >> state >> ppid;
    if (ppid == parent) v.push_back({std::stoi(name), state});
  }
  return v;
}

bool gone(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  const std::string stat((std::istreambuf_iterator<char>(in)), {});
  const size_t close = stat.rfind(')');
  return close == std::string::npos || stat.substr(close + 2, 1) == "Z";  // reaped or a zombie
}

// A sweep killed with SIGKILL takes its running episodes with it (one of them hangs forever).
TEST(Sweep, KillNineOfTheSweepEndsItsRunningEpisodes) {
  const fs::path d = dir("orphans");
  const fs::path spec = d / "s.yaml";
  std::ofstream(spec) << "name: orphans\nscenarios: [" << kPlain << "]\n"
                      << "grid:\n  rover.max_speed_mps: [0.1]\nseeds: [5, 6]\n";
  const std::string launcher = failing_launcher(d, {{5, "hang"}}).substr(12);
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string o = (d / "out").string(), s = spec.string();
    freopen("/dev/null", "w", stderr);
    freopen("/dev/null", "w", stdout);
    execl(ROVERLOOP_BINARY, ROVERLOOP_BINARY, "sweep", s.c_str(), "--jobs", "2", "--out", o.c_str(),
          "--launcher", launcher.c_str(), nullptr);
    _exit(127);
  }
  std::vector<std::pair<pid_t, char>> kids;
  for (int i = 0; i < 400 && kids.size() < 2; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
    kids = children_of(pid);
  }
  ASSERT_EQ(kids.size(), 2u) << "the sweep started its two episodes";
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // past the children's exec
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  bool all_gone = false;
  for (int i = 0; i < 200 && !all_gone; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
    all_gone = true;
    for (const auto& [k, state] : kids) all_gone &= gone(k);
  }
  for (const auto& [k, state] : kids) kill(k, SIGKILL);  // (tidy up when the test fails)
  EXPECT_TRUE(all_gone) << "an episode outlived its sweep by 5 s";
}

}  // namespace
