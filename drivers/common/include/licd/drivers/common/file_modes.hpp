#pragma once
// Files and directories with explicit modes, whatever the caller's umask: started with
// umask 000, a recording must not be world-writable (0777/0666). Recordings are readable by
// the service's group (an operator's tools), by nobody else.
#include <sys/types.h>

#include <filesystem>

namespace licd {

inline constexpr mode_t kRecordingDirectoryMode = 0750;
inline constexpr mode_t kRecordingFileMode = 0640;

// mkdir -p: every directory it creates gets exactly `mode` (the umask does not apply);
// existing ones are left as they are. Throws std::filesystem::filesystem_error.
void create_directories_with_mode(const std::filesystem::path& dir, mode_t mode = kRecordingDirectoryMode);

// Creates (or truncates) the file with exactly `mode`, for a writer that opens it next
// (std::ofstream, fopen, pcap_dump_open, cv::imwrite): they keep an existing file's mode.
// Throws std::filesystem::filesystem_error.
void create_file_with_mode(const std::filesystem::path& file, mode_t mode = kRecordingFileMode);

}  // namespace licd
