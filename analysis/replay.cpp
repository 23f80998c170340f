#include "analysis/replay.h"

#include <stdexcept>

#include "core/atomic_file.h"
#include "replay_page_html.h"  // kReplayPageHtml, generated from analysis/replay_page.html

namespace uavarena {

namespace {

// Where `marker` is in the template, which has each marker exactly once.
size_t marker_at(const std::string& page, const std::string& marker) {
  const size_t at = page.find(marker);
  if (at == std::string::npos || page.find(marker, at + 1) != std::string::npos)
    throw std::logic_error("replay page template: marker " + marker + " is not there once");
  return at;
}

std::string html_escaped(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace

std::string embedded_json(const std::string& json) {
  std::string out;
  out.reserve(json.size());
  for (size_t i = 0; i < json.size(); ++i) {
    out += json[i];
    if (json[i] == '<' && i + 1 < json.size() && json[i + 1] == '/') out += '\\';
  }
  return out;
}

std::string replay_page(const Trajectory& t, const std::string& title) {
  // Both markers are found in the template first, so that neither value is searched.
  const std::string page = kReplayPageHtml, title_marker = "@TITLE@", data_marker = "@EPISODE@";
  const size_t title_at = marker_at(page, title_marker), data_at = marker_at(page, data_marker);
  if (title_at > data_at) throw std::logic_error("replay page template: @TITLE@ after @EPISODE@");
  return page.substr(0, title_at) + html_escaped(title) +
         page.substr(title_at + title_marker.size(), data_at - title_at - title_marker.size()) +
         embedded_json(trajectory_json(t)) + page.substr(data_at + data_marker.size());
}

void write_replay(const Trajectory& t, const std::string& title, const std::string& path) {
  write_file_atomic(path, replay_page(t, title));
}

std::string replay_title(const Trajectory& t) {
  return "collector " + t.collector_label + " vs jammer " + t.jammer_label + ", seed " +
         std::to_string(t.seed) + ", episode " + std::to_string(t.episode);
}

}  // namespace uavarena
