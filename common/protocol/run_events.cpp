#include "common/protocol/run_events.h"

#include <cstdio>

namespace herding::core {
namespace {

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

}  // namespace

std::string eventJsonLine(const std::string& process, const RunEvent& event, const std::string& text) {
  std::string line = "{\"process\":" + quoted(process) + ",\"event\":" + quoted(event.kind);
  if (!event.agent.empty()) line += ",\"agent\":" + quoted(event.agent);
  if (event.step >= 0) line += ",\"step\":" + std::to_string(event.step);
  return line + ",\"text\":" + quoted(text) + "}";
}

}  // namespace herding::core
