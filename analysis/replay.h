// The replay page of one episode: a self-contained HTML file (script, style and the episode's
// data inline, nothing fetched) that plays the episode on a map with controls (play / pause,
// speed, step, a time slider) and a side panel (time, data collected, DR so far, each agent's
// reward terms, the outcome). `#t=SECONDS` or `#end` in its URL opens it at that moment.
//
// The page is the template analysis/replay_page.html, compiled in, with the episode's JSON
// (trajectory_json: the data `trajectory --json` writes) and its title put in.
#pragma once

#include <string>

#include "analysis/trajectory.h"

namespace uavarena {

// The page's HTML for `t`, titled `title`.
std::string replay_page(const Trajectory& t, const std::string& title);

// The text a page embeds as its episode data: the JSON with "</" written "<\/", so that no
// string in it can end the <script> element that holds it (JSON reads both alike).
std::string embedded_json(const std::string& json);

// Writes replay_page(t, title) to `path` atomically (write_file_atomic).
void write_replay(const Trajectory& t, const std::string& title, const std::string& path);

// The default title of a replay: "collector C vs jammer J, seed S, episode E".
std::string replay_title(const Trajectory& t);

}  // namespace uavarena
