// How a command's output folder ended, and stopping long commands cleanly.
//
// Every folder that `run` and `record` write carries a `status` in its summary.json or
// meta.json: "complete" (everything was written), "interrupted" (SIGINT or SIGTERM: the frame
// under way was finished and every file written for the frames so far) or "failed" (an error
// ended it; the message is under "error"). A folder without that file was ended by SIGKILL or
// a crash. One field tells a complete folder from any other.
#pragma once

#include <filesystem>
#include <initializer_list>
#include <string>
#include <vector>

namespace roverloop {

inline constexpr const char* kStatusComplete = "complete";
inline constexpr const char* kStatusInterrupted = "interrupted";
inline constexpr const char* kStatusFailed = "failed";

// The exit status after an interruption by signal `sig`: 128 + sig, as a shell reports it.
inline constexpr int kInterruptedStatusBase = 128;

// The first SIGINT or SIGTERM asks the command to stop after the frame under way (it then
// writes its files as usual); a second one ends the process at once.
void install_stop_handlers();
// The signal that asked to stop, 0 when none.
int stop_signal();
const char* signal_name(int sig);

// Marks the folder of a command that an error ended: `path` (its summary.json or meta.json)
// becomes {"status": "failed", "error": what}. Best effort: a folder that cannot be written
// keeps what it has.
void mark_failed(const std::string& path, const std::string& what);

// What marks the folder of another command: an episode's summary.json (run), a recording's
// meta.json (record).
struct OtherOutput {
  const char* marker;
  const char* what;
};
inline constexpr OtherOutput kEpisodeFolder{"summary.json", "an episode's results"};
inline constexpr OtherOutput kRecordingFolder{"meta.json", "a recording"};

// Refuses an output folder that holds another command's results, which `command`'s files would
// replace in part and mix with: an InputError naming the folder and the fix.
void refuse_other_outputs(const std::filesystem::path& dir, const std::string& command,
                          std::initializer_list<OtherOutput> others);

// Removes what an earlier run of the same command left in `dir`: each of `names` (a file or a
// folder), every folder whose name matches `folder_pattern` (a regular expression; empty:
// none), and temporary files of an unfinished write. Files the command does not write stay,
// and so do symbolic links (the output is written through them).
// Returns how many entries were removed.
int remove_earlier_outputs(const std::filesystem::path& dir, const std::vector<std::string>& names,
                           const std::string& folder_pattern = "");

}  // namespace roverloop
