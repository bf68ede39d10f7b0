#pragma once
// The viewer page of herd_logger serve: tools/logger/foxglove/viewer_page.html, embedded at build time.
#include <string>

namespace herding::logger {
const std::string& viewerPage();
}
