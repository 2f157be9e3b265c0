// roverloop: a closed-loop simulator of a tracked planetary rover with the vision navigator of
// Makhoul, Gao and Shala embedded. A thin main: the subcommands live in *_cmd.cc.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>

#include "tools/commands.h"
#include "tools/input_error.h"
#include "tools/subprocess.h"

namespace {

int roverloop_main(int argc, char** argv) {
  // FFmpeg and OpenCV speak only on errors of their own; ours are reported as one line
  setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", 0);
  setenv("OPENCV_LOG_LEVEL", "ERROR", 0);
  CLI::App app{"roverloop: a tracked Mars rover, its vision navigator and the loop between them"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "roverloop " ROVERLOOP_VERSION);
  int exit_code = 0;
  roverloop::add_run_command(app, exit_code);
  roverloop::add_regress_command(app, exit_code);
  roverloop::add_record_command(app, exit_code);
  roverloop::add_sweep_command(app, exit_code);
  roverloop::add_replay_command(app, exit_code);
  roverloop::add_world_command(app, exit_code);
  roverloop::add_render_command(app, exit_code);
  roverloop::add_docs_command(app, exit_code);
  try {
    if (argc > 1 && argv[1][0] != '-') {  // CLI11 would call a misspelt command missing
      std::string names;
      bool known = false;
      for (const CLI::App* c : app.get_subcommands([](const CLI::App*) { return true; })) {
        known = known || c->get_name() == argv[1];
        names += (names.empty() ? "" : ", ") + c->get_name();
      }
      if (!known)
        throw roverloop::InputError(std::string("'") + argv[1] + "' is not a command; the " +
                                    "commands are " + names + " (roverloop --help)");
    }
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version end here with status 0; CLI11's own codes for a bad command line
    // (105 and up) become the status of every other bad input
    return app.exit(e) == 0 ? 0 : roverloop::kBadInputStatus;
  } catch (const roverloop::InputError& e) {
    std::fprintf(stderr, "roverloop: error: %s\n", e.what());
    return roverloop::kBadInputStatus;
  } catch (const std::filesystem::filesystem_error& e) {
    // a path given on the command line that the system refuses (too long, not searchable)
    std::fprintf(stderr, "roverloop: error: %s; check the path\n", e.what());
    return roverloop::kBadInputStatus;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "roverloop: internal error: %s\n", e.what());
    return roverloop::kInternalErrorStatus;
  }
  return exit_code;
}

}  // namespace

int main(int argc, char** argv) {
  // sweep and regress fork their episodes from this process instead of exec'ing it again
  const char* exec = std::getenv("ROVERLOOP_EPISODE_EXEC");
  if (!exec || std::string(exec) != "1") roverloop::set_self_main(&roverloop_main);
  return roverloop_main(argc, argv);
}
