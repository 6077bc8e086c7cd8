// `frameplan bench --timeline`: the timeline path of the bench command (bench_command.cpp
// parses the flags and the core split, then calls this).
#pragma once

#include <string>

namespace frameplan::cli {

struct TimelineCliOptions {
  std::string timeline;  // the timeline file
  std::string db;        // the performance database (created when missing)
  std::string platform = "osmesa";
  std::string command_line;  // recorded with the run
  bool time_passes = false;
  bool json = false;
};

// Exit status 0; bad input (the timeline, the database) throws std::invalid_argument.
int run_timeline_bench_command(const TimelineCliOptions& options);

}  // namespace frameplan::cli
