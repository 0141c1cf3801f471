#include "io/atomic_file.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace slamlab {

namespace fs = std::filesystem;

std::string temporary_path_for(const std::string& path) {
  return path + ".tmp" + std::to_string(::getpid());
}

bool move_into_place(const std::string& temporary, const std::string& path, std::string* error) {
  std::error_code ec;
  fs::rename(temporary, path, ec);
  if (!ec) return true;
  if (error) *error = "cannot write " + path + ": " + ec.message();
  std::error_code ignored;
  fs::remove(temporary, ignored);
  return false;
}

namespace {

bool write_with(const std::string& path, const std::function<void(std::ostream&)>& write,
                std::string* error) {
  const fs::path target(path);
  if (target.has_parent_path()) {
    std::error_code ec;
    fs::create_directories(target.parent_path(), ec);
    if (ec) {
      if (error) *error = "cannot write " + path + ": " + ec.message();
      return false;
    }
  }
  const std::string temporary = temporary_path_for(path);
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    try {
      if (out) write(out);
    } catch (...) {
      out.close();
      std::error_code ignored;
      fs::remove(temporary, ignored);
      throw;
    }
    if (out) out.flush();
    if (!out) {
      if (error) *error = "cannot write " + path + ": " + std::strerror(errno);
      std::error_code ignored;
      fs::remove(temporary, ignored);
      return false;
    }
  }
  return move_into_place(temporary, path, error);
}

}  // namespace

bool write_file_atomically(const std::string& path, std::string_view bytes, std::string* error) {
  return write_with(
      path,
      [bytes](std::ostream& out) {
        out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
      },
      error);
}

void write_file_atomically_with(const std::string& path,
                                const std::function<void(std::ostream&)>& write) {
  std::string error;
  if (!write_with(path, write, &error)) throw std::runtime_error(error);
}

void write_file_atomically(const std::string& path, std::string_view bytes) {
  std::string error;
  if (!write_file_atomically(path, bytes, &error)) throw std::runtime_error(error);
}

}  // namespace slamlab
