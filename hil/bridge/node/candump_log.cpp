#include "node/candump_log.hpp"

#include <utility>

namespace lunar::bridge {

void format_candump(std::int64_t wall_ns, const std::string& iface, const hil::CanFrame& f, char* buf,
                    std::size_t size) {
  const bool fd = (f.flags & hil::CanFrame::kFd) != 0;
  const bool ext = (f.flags & hil::CanFrame::kExtended) != 0;
  int n = std::snprintf(buf, size, ext ? "(%lld.%06lld) %s %08X#" : "(%lld.%06lld) %s %03X#",
                        static_cast<long long>(wall_ns / 1'000'000'000),
                        static_cast<long long>((wall_ns % 1'000'000'000) / 1000), iface.c_str(),
                        static_cast<unsigned>(f.id));
  if (fd && n > 0 && static_cast<std::size_t>(n) + 2 < size) {
    n += std::snprintf(buf + n, size - static_cast<std::size_t>(n), "#%X",
                       static_cast<unsigned>((f.flags & hil::CanFrame::kBrs) != 0 ? 1 : 0));
  }
  for (std::size_t i = 0; i < f.len && n > 0 && static_cast<std::size_t>(n) + 3 < size; ++i) {
    n += std::snprintf(buf + n, size - static_cast<std::size_t>(n), "%02X", f.data[i]);
  }
}

CandumpLog::CandumpLog(std::string path, std::string iface) : path_(std::move(path)), iface_(std::move(iface)) {
  file_ = std::fopen(path_.c_str(), "w");
}

CandumpLog::~CandumpLog() {
  close();
}

void CandumpLog::write(std::int64_t wall_ns, const hil::CanFrame& f) {
  if (file_ == nullptr) {
    return;
  }
  char line[200];
  format_candump(wall_ns, iface_, f, line, sizeof line);
  if (std::fputs(line, file_) < 0 || std::fputc('\n', file_) < 0) {
    failed_ = true;
  }
  ++lines_;
}

void CandumpLog::flush_if_due() {
  const auto now = std::chrono::steady_clock::now();
  if (file_ != nullptr && now - last_flush_ >= std::chrono::seconds(1)) {
    failed_ = std::fflush(file_) != 0 || failed_;
    last_flush_ = now;
  }
}

void CandumpLog::close() {
  if (file_ != nullptr) {
    failed_ = std::fclose(file_) != 0 || failed_;
    file_ = nullptr;
  }
}

}  // namespace lunar::bridge
