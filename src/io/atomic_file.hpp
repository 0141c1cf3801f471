#pragma once

// Every output file is written to a temporary name beside it and renamed into place, so a
// reader (a browser, a script, a second run) never sees a half-written file.

#include <functional>
#include <iosfwd>
#include <string>
#include <string_view>

namespace slamlab {

// The temporary name for path: path + ".tmp" + the process id, so two processes writing
// the same file never write into each other's temporary.
std::string temporary_path_for(const std::string& path);

// Renames temporary onto path. On failure removes temporary, sets *error (may be null) to
// "cannot write PATH: REASON" and returns false.
bool move_into_place(const std::string& temporary, const std::string& path, std::string* error);

// Writes bytes to temporary_path_for(path), creating path's folder if missing, then moves
// it into place. On failure nothing is left behind, *error says why, and it returns false.
bool write_file_atomically(const std::string& path, std::string_view bytes, std::string* error);

// The same, throwing std::runtime_error with that message.
void write_file_atomically(const std::string& path, std::string_view bytes);

// The same for a file too large to hold as one string: `write` puts its bytes on the stream
// of the temporary. Throws std::runtime_error as above; an exception from `write` removes
// the temporary and passes on.
void write_file_atomically_with(const std::string& path,
                                const std::function<void(std::ostream&)>& write);

}  // namespace slamlab
