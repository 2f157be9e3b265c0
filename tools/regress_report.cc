#include "tools/regress_report.h"

#include <cstdio>
#include <opencv2/imgcodecs.hpp>  // IMREAD_COLOR (the decoders are in the media module)
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tools/input_error.h"
#include "tools/media.h"
#include "tools/output_file.h"
#include "tools/stats.h"

namespace roverloop {
namespace fs = std::filesystem;

std::string markup_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

namespace {

std::string base64(const std::vector<unsigned char>& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string o;
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = (in[i] << 16) | (in[i + 1] << 8) | in[i + 2];
    for (int s : {18, 12, 6, 0}) o += k[(v >> s) & 63];
  }
  if (i + 1 == in.size()) {
    const unsigned v = in[i] << 16;
    o += k[(v >> 18) & 63];
    o += k[(v >> 12) & 63];
    o += "==";
  } else if (i + 2 == in.size()) {
    const unsigned v = (in[i] << 16) | (in[i + 1] << 8);
    for (int s : {18, 12, 6}) o += k[(v >> s) & 63];
    o += '=';
  }
  return o;
}

// A map, shrunk to `width` px, as a data URI (empty when there is none).
std::string thumbnail(const fs::path& png, int width) {
  const cv::Mat m = media::api().read(png.string(), cv::IMREAD_COLOR);
  if (m.empty()) return "";
  cv::Mat t;
  cv::resize(m, t, {width, std::max(1, m.rows * width / m.cols)}, 0, 0, cv::INTER_AREA);
  std::vector<unsigned char> buf;
  encode_png(t, kPngFast, buf);
  return "data:image/png;base64," + base64(buf);
}

// The success rate's Wilson interval on a 0..1 scale, with the bound and the baseline marked.
std::string rate_svg(int k, int n, double min_bound, double baseline) {
  const Wilson w = wilson_interval(k, n);
  auto x = [](double v) { return 10 + 180 * v; };
  char b[1024];
  std::snprintf(b, sizeof b,
                "<svg width=\"200\" height=\"24\" role=\"img\"><title>%d/%d, 95 %% Wilson "
                "[%.2f, %.2f]</title><line x1=\"10\" y1=\"12\" x2=\"190\" y2=\"12\" "
                "stroke=\"#ddd\"/><line x1=\"%.1f\" y1=\"12\" x2=\"%.1f\" y2=\"12\" "
                "stroke=\"#555\" stroke-width=\"4\"/><circle cx=\"%.1f\" cy=\"12\" r=\"4\"/>",
                k, n, w.low, w.high, x(w.low), x(w.high), n ? x(double(k) / n) : x(0));
  std::string s = b;
  if (min_bound >= 0) {
    std::snprintf(b, sizeof b,
                  "<line x1=\"%.1f\" y1=\"3\" x2=\"%.1f\" y2=\"21\" stroke=\"#c00\" "
                  "stroke-width=\"2\"><title>bound %.2f</title></line>",
                  x(min_bound), x(min_bound), min_bound);
    s += b;
  }
  if (baseline >= 0) {
    std::snprintf(b, sizeof b,
                  "<line x1=\"%.1f\" y1=\"3\" x2=\"%.1f\" y2=\"21\" stroke=\"#06c\" "
                  "stroke-dasharray=\"3,2\" stroke-width=\"2\"><title>baseline "
                  "%.2f</title></line>",
                  x(baseline), x(baseline), baseline);
    s += b;
  }
  return s + "</svg>";
}

}  // namespace

void write_regress_report(const fs::path& dir, const nlohmann::json& results,
                          const nlohmann::json& baseline, const fs::path& out) {
  make_output_folder(dir.string());
  std::error_code ec;
  int failed = 0;
  for (const auto& c : results) failed += !c.value("pass", false);
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>roverloop "
       "regress: "
    << results.size() - failed << " of " << results.size()
    << " pass</title>\n<style>body{font:14px sans-serif;margin:2em}table{border-collapse:"
       "collapse}td,th{border-bottom:1px solid #ddd;padding:6px;vertical-align:top;text-align:"
       "left}.ok{color:#070}.fail{color:#c00;font-weight:bold}img{border:1px solid #ccc}"
       "</style></head>\n<body>\n<h1>roverloop regress</h1>\n<p id=\"summary\">"
    << results.size() << " scenarios, " << failed
    << " failed. A rate fails when it is significantly worse than its bound (one-sided exact "
       "test); the bar is the success rate's 95 % Wilson interval, red the bound, dashed blue "
       "the baseline."
    << (baseline.is_null() ? " No baseline was given." : "") << "</p>\n<table>\n"
    << "<tr><th>scenario</th><th>result</th><th>success</th><th>expected</th><th>measured</th>"
       "<th>map</th><th>episodes that did not succeed</th><th>changed from the baseline</th>"
       "</tr>\n";
  for (const auto& c : results) {
    const std::string name = c.value("scenario", "");
    const nlohmann::json& eps = c["episodes"];
    int k = 0, n = 0;
    for (const auto& e : eps) {
      ++n;
      k += e.value("outcome", "") == "success";
    }
    const nlohmann::json* base = nullptr;
    if (!baseline.is_null() && baseline.contains("scenarios") &&
        baseline["scenarios"].contains(name))
      base = &baseline["scenarios"][name];
    double base_rate = -1;
    if (base && (*base)["episodes_run"].get<int>() > 0)
      base_rate = (*base)["successes"].get<double>() / (*base)["episodes_run"].get<double>();
    const double min_bound = c.value("success_rate_min", -1.0);
    auto episode_dir = [&](const nlohmann::json& e) {
      const int seed = e.value("seed", -1);
      fs::path d = out / name;
      if (seed >= 0) d /= "seed-" + std::to_string(seed);
      return d;
    };
    std::string links, changed, map;
    fs::path map_png;
    for (const auto& e : eps) {
      const std::string outcome = e.value("outcome", "");
      const fs::path d = episode_dir(e);
      if (map_png.empty() && outcome != "success") map_png = d / "map.png";
      if (outcome != "success") {
        const fs::path rel = fs::relative(d / "summary.json", dir, ec);
        links += "<a href=\"" + markup_escape(rel.generic_string()) + "\">seed " +
                 std::to_string(e.value("seed", -1)) + ": " + markup_escape(outcome) + "</a>";
        if (fs::exists(d / "overlay.mp4"))
          links += " (<a href=\"" +
                   markup_escape(fs::relative(d / "overlay.mp4", dir, ec).generic_string()) +
                   "\">video</a>)";
        if (fs::exists(d / "map.png"))
          links += " (<a href=\"" +
                   markup_escape(fs::relative(d / "map.png", dir, ec).generic_string()) +
                   "\">map</a>)";
        links += "<br>";
      }
      if (base) {
        const std::string seed = std::to_string(e.value("seed", -1));
        const auto& be = (*base)["episodes"];
        if (be.contains(seed) && be[seed].value("outcome", "") != outcome)
          changed += "seed " + seed + ": " + markup_escape(be[seed].value("outcome", "")) +
                     " &rarr; " + markup_escape(outcome) + "<br>";
      }
    }
    if (map_png.empty() && !eps.empty()) map_png = episode_dir(eps[0]) / "map.png";
    const std::string uri = thumbnail(map_png, 160);
    if (!uri.empty()) map = "<img alt=\"map of " + markup_escape(name) + "\" src=\"" + uri + "\">";
    const bool pass = c.value("pass", false);
    h << "<tr id=\"scenario-" << markup_escape(name) << "\" class=\"scenario\"><td>"
      << markup_escape(name) << "</td><td class=\"" << (pass ? "ok\">ok" : "fail\">FAIL")
      << "</td><td>" << rate_svg(k, n, min_bound, base_rate) << "<br>" << k << "/" << n
      << (base ? " (baseline " + std::to_string((*base)["successes"].get<int>()) + "/" +
                     std::to_string((*base)["episodes_run"].get<int>()) + ")"
               : "")
      << "</td><td>" << markup_escape(c.value("expect", "")) << "</td><td>"
      << markup_escape(c.value("measured", "")) << "</td><td>" << map << "</td><td>"
      << (links.empty() ? "none" : links) << "</td><td>"
      << (base ? (changed.empty() ? "none" : changed) : "no baseline") << "</td></tr>\n";
  }
  h << "</table>\n<p>Reproduce an episode: <code>roverloop run SCENARIO --set seed=N</code> "
       "(with its overlay video).</p>\n</body></html>\n";
  write_file((dir / "index.html").string(), h.str());
}

}  // namespace roverloop
