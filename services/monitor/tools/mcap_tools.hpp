#pragma once
/// lunar-monitor's commands on a recording:
///   lunar-monitor info RUN.mcap [--json]                 channels, counts, time range, gaps, chunks
///   lunar-monitor export RUN.mcap --topic T --csv FILE   one topic's messages, a column per field
///   lunar-monitor replay RUN.mcap [--speed X|max]        the recording through the live stream
/// A truncated or corrupt file: one line "RUN.mcap: byte N: what was wrong" on stderr and exit 2
/// (what was read before it is still shown, exported or replayed when the file was only cut).

namespace lunar::monitor {

/// Whether argv[1] names one of these commands.
bool is_mcap_tool(int argc, char** argv);
/// Runs the command of argv[1]; the process's exit code.
int run_mcap_tool(int argc, char** argv);

}  // namespace lunar::monitor
