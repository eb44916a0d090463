// One logging sink for all libraries; nodes forward it to rosout, CLIs to stderr.
#pragma once

#include <functional>
#include <sstream>
#include <string>

namespace quadplan {

enum class LogLevel { kDebug = 0, kInfo, kWarn, kError };

using LogSink = std::function<void(LogLevel, const std::string&)>;

// Replaces the process-wide sink (default: stderr, level >= kInfo). Returns the previous one.
LogSink setLogSink(LogSink sink);
void setLogLevel(LogLevel min_level);
void logMessage(LogLevel level, const std::string& msg);

namespace detail {
inline void appendAll(std::ostringstream&) {}
template <class T, class... R>
void appendAll(std::ostringstream& os, const T& v, const R&... rest) {
  os << v;
  appendAll(os, rest...);
}
}  // namespace detail

template <class... Args>
void logf(LogLevel level, const Args&... args) {
  std::ostringstream os;
  detail::appendAll(os, args...);
  logMessage(level, os.str());
}
template <class... Args>
void logInfo(const Args&... a) { logf(LogLevel::kInfo, a...); }
template <class... Args>
void logWarn(const Args&... a) { logf(LogLevel::kWarn, a...); }
template <class... Args>
void logError(const Args&... a) { logf(LogLevel::kError, a...); }
template <class... Args>
void logDebug(const Args&... a) { logf(LogLevel::kDebug, a...); }

}  // namespace quadplan
