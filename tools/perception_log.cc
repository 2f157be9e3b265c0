#include "tools/perception_log.h"

#include <cmath>

namespace roverloop {

static double r3(double v) { return std::round(v * 1000.0) / 1000.0; }

nlohmann::json perception_json(const nav::Decision& d) {
  using nlohmann::json;
  json corners = json::array();
  for (const cv::Point2f& c : d.corners) corners.push_back({r3(c.x), r3(c.y)});
  json flow = json::array();
  for (const nav::FlowVector& f : d.flow)
    flow.push_back({r3(f.from.x), r3(f.from.y), r3(f.to.x), r3(f.to.y)});
  json ttc = json::array();
  for (const nav::FeatureTtc& t : d.flow_ttc) ttc.push_back(t.ok ? json(r3(t.seconds)) : json());
  json clusters = json::array();
  for (const nav::ClusterInfo& c : d.clusters)
    clusters.push_back({{"centroid", {r3(c.centroid.x), r3(c.centroid.y)}},
                        {"members", c.members},
                        {"left", c.left},
                        {"right", c.right},
                        {"ttc_s", c.ttc.ok ? json(r3(c.ttc.value_s)) : json()},
                        {"ttc_mean_s", c.ttc.count ? json(r3(c.ttc.mean_s)) : json()},
                        {"ttc_features", c.ttc.count},
                        {"exit_s", std::isfinite(c.exit_s) ? json(r3(c.exit_s)) : json()},
                        {"threat", c.threat}});
  json j = {
      {"frame", d.frame},
      {"t_s", r3(d.t_s)},
      {"corners", std::move(corners)},
      {"new_corners", d.new_corners},
      {"flow", std::move(flow)},
      {"flow_ttc_s", std::move(ttc)},
      {"flow_cluster", d.flow_cluster},
      {"clusters", std::move(clusters)},
      {"foe",
       {{"x", r3(d.foe.foe.x)},
        {"y", r3(d.foe.foe.y)},
        {"ok", d.foe.ok},
        {"status", nav::to_string(d.foe.status)},
        {"residual", r3(d.foe.residual_px)},
        {"used", d.foe.vectors_used},
        {"expanding", d.foe.expanding}}},
      {"decision",
       {{"behaviour", nav::to_string(d.behaviour)},
        {"forward", r3(d.command.forward)},
        {"turn", r3(d.command.turn)},
        {"reason", d.reason}}},
  };
  if (!d.flow_place.empty()) {  // the ground model's place of each vector with a TTC
    json place = json::array();
    for (size_t i = 0; i < d.flow_place.size(); ++i) {
      const nav::FeaturePlace& f = d.flow_place[i];
      place.push_back(i < d.flow_ttc.size() && d.flow_ttc[i].ok
                          ? json{r3(f.lateral_m), r3(f.height_m), f.obstacle}
                          : json());
    }
    j["flow_place"] = std::move(place);  // [lateral m, height m, obstacle] per flow vector
    j["ground"] = {
        {"odometry_mps", r3(d.speed_mps)},
        {"fitted", d.ground.fitted},
        {"features", d.ground.features},
        {"tz_mps", r3(d.ground.tz_mps)},
        {"normal", {r3(d.ground.normal.x()), r3(d.ground.normal.y()), r3(d.ground.normal.z())}}};
  }
  if (d.target.designated)
    j["target"] = {{"x", r3(d.target.position.x)},
                   {"y", r3(d.target.position.y)},
                   {"tracked", d.target.tracked},
                   {"lost", d.target.lost},
                   {"reached", d.target.reached},
                   {"support", d.target.support},
                   {"ttc_s", d.target.ttc_ok ? json(r3(d.target.ttc_s)) : json()}};
  return j;
}

}  // namespace roverloop
