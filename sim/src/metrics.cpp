#include "metrics.hpp"

#include <algorithm>
#include <cmath>

#include "scenario_model.hpp"

namespace endoswarm::sim {

MetricsRecorder::MetricsRecorder(const World& world, double duration_s,
                                 std::vector<std::string> glands)
    : glands_(std::move(glands)) {
  const auto& sc = world.scenario();
  tick_s_ = sc.timing.tick_s;
  sample_every_ticks_ = std::max(1LL, std::llround(sc.metrics_sample_interval_s / tick_s_));
  // At most about 200 series points, never closer than 10 s.
  series_every_ticks_ = std::max(1LL, std::llround(std::max(10.0, duration_s / 200) / tick_s_));
  cell_m_ = sc.coverage_cell_m;
  entrance_radius2_ = sc.entrance_radius_m * sc.entrance_radius_m;
  cells_x_ = std::max(1, static_cast<int>(std::ceil(sc.arena_width_m / cell_m_)));
  cells_y_ = std::max(1, static_cast<int>(std::ceil(sc.arena_height_m / cell_m_)));
  visited_.assign(static_cast<std::size_t>(cells_x_) * cells_y_, 0);
  sample(world);
}

double MetricsRecorder::mean_nearest_neighbour_m(const World& world) const {
  const int n = world.robot_count();
  if (n < 2) return 0;
  const auto& sc = world.scenario();
  auto distance2 = [&](int i, int k) {
    const auto& a = world.robot(i);
    const auto& b = world.robot(k);
    const double dx = a.x_m - b.x_m, dy = a.y_m - b.y_m;
    return dx * dx + dy * dy;
  };
  bool inside = true;
  for (int i = 0; i < n; ++i) {
    const auto& r = world.robot(i);
    inside = inside && r.x_m >= 0 && r.y_m >= 0 && r.x_m <= sc.arena_width_m &&
             r.y_m <= sc.arena_height_m;
  }
  double sum = 0;
  if (n <= 64 || !inside) {  // every pair
    for (int i = 0; i < n; ++i) {
      double best2 = 1e300;
      for (int k = 0; k < n; ++k)
        if (k != i) best2 = std::min(best2, distance2(i, k));
      sum += std::sqrt(best2);
    }
    return sum / n;
  }
  // Robots in a grid of about two a cell; each one's nearest neighbour from rings
  // of cells around its own, until the next ring lies beyond the nearest found
  // (a cell k rings out is at least (k - 1) cells away). The same minimum as
  // every pair gives, exactly.
  if (nn_grid_.cells.empty())  // the arena and the robot count stay for the run
    nn_grid_.reset(sc.arena_width_m, sc.arena_height_m,
                   std::max(1.0, std::sqrt(2 * sc.arena_width_m * sc.arena_height_m / n)));
  const double cell_m = nn_grid_.cell_m;
  nn_grid_.clear();
  for (int i = 0; i < n; ++i) nn_grid_.insert({world.robot(i).x_m, world.robot(i).y_m}, i);
  for (int i = 0; i < n; ++i) {
    const auto& r = world.robot(i);
    const int cx = nn_grid_.column(r.x_m), cy = nn_grid_.row(r.y_m);
    double best2 = 1e300;
    for (int ring = 0; ring <= std::max(nn_grid_.nx, nn_grid_.ny); ++ring) {
      const double gap_m = (ring - 1) * cell_m;
      if (ring > 1 && best2 <= gap_m * gap_m) break;
      for (int y = std::max(0, cy - ring); y <= std::min(nn_grid_.ny - 1, cy + ring); ++y)
        for (int x = std::max(0, cx - ring); x <= std::min(nn_grid_.nx - 1, cx + ring); ++x) {
          if (std::max(std::abs(x - cx), std::abs(y - cy)) != ring) continue;
          for (const int k : nn_grid_.cell(x, y))
            if (k != i) best2 = std::min(best2, distance2(i, k));
        }
    }
    sum += std::sqrt(best2);
  }
  return sum / n;
}

void MetricsRecorder::sample(const World& world) {
  for (int i = 0; i < world.robot_count(); ++i) {
    const auto& r = world.robot(i);
    const int cx = std::clamp(static_cast<int>(std::floor(r.x_m / cell_m_)), 0, cells_x_ - 1);
    const int cy = std::clamp(static_cast<int>(std::floor(r.y_m / cell_m_)), 0, cells_y_ - 1);
    auto& cell = visited_[static_cast<std::size_t>(cy) * cells_x_ + cx];
    if (!cell) cell = 1, ++visited_count_;
  }
  if (world.robot_count() > 1) {
    nn_sum_m_ += mean_nearest_neighbour_m(world);
    ++nn_samples_;
  }
}

void MetricsRecorder::on_tick(const World& world,
                              std::span<const controller::Snapshot* const> snapshots) {
  ++ticks_;
  for (int i = 0; i < world.robot_count(); ++i) {
    const auto& r = world.robot(i);
    if (r.crashed || r.battery_empty) continue;
    const auto& s = *snapshots[i];
    fap_s_[static_cast<std::size_t>(s.active_fap)] += tick_s_;
    if (r.docked) docked_s_ += tick_s_;
    if (s.beacon_on) beacon_s_ += tick_s_;
    if (r.carrying) {
      for (const auto& b : world.scenario().bins) {
        const double dx = r.x_m - b.entrance.x, dy = r.y_m - b.entrance.y;
        if (dx * dx + dy * dy <= entrance_radius2_) {
          entrance_carrying_s_ += tick_s_;
          break;
        }
      }
    }
    ++active_ticks_;
    for (std::size_t g = 0; g < s.gland_count && g < concentration_sum_.size(); ++g)
      concentration_sum_[g] += s.concentration[g];
    if (s.active_fap != controller::Fap::none) continue;
    // The behaviour with the largest motor output drives the robot most.
    std::size_t best = 0;
    double best_magnitude = -1;
    for (std::size_t b = 0; b < controller::behaviour_count; ++b) {
      const auto& m = s.behaviour_output[b];
      const double magnitude = std::abs(m.left_mps) + std::abs(m.right_mps);
      if (magnitude > best_magnitude) best = b, best_magnitude = magnitude;
    }
    dominant_s_[best] += tick_s_;
  }
  if (ticks_ % sample_every_ticks_ == 0) sample(world);
  if (ticks_ % series_every_ticks_ == 0) {
    const double cells = static_cast<double>(visited_.size());
    series_.push_back({{"t_s", static_cast<double>(ticks_) * tick_s_},
                       {"collected", world.collected()},
                       {"mean_nearest_neighbour_m",
                        world.robot_count() > 1 ? nlohmann::json(mean_nearest_neighbour_m(world))
                                                : nlohmann::json()},
                       {"coverage_fraction", static_cast<double>(visited_count_) / cells}});
  }
}

nlohmann::json MetricsRecorder::finish(const World& world, const std::vector<Event>& events) const {
  const int n = world.robot_count();
  auto per_robot = nlohmann::json::array(), distance = nlohmann::json::array();
  double total_distance_m = 0;
  int crashed_robots = 0, battery_empty = 0, crashes = 0, contacts = 0, recharges = 0;
  for (int i = 0; i < n; ++i) {
    const auto& r = world.robot(i);
    per_robot.push_back(r.collected);
    distance.push_back(r.distance_m);
    total_distance_m += r.distance_m;
    crashed_robots += r.crashed;
    battery_empty += r.battery_empty;
    crashes += r.crashes;
    contacts += r.contacts;
    recharges += r.recharges;
  }
  int pickups_ok = 0, pickups_failed = 0, drops_ok = 0, drops_failed = 0;
  for (const auto& e : events) {
    if (e.kind == EventKind::pickup) (e.success ? pickups_ok : pickups_failed)++;
    if (e.kind == EventKind::drop) (e.success ? drops_ok : drops_failed)++;
  }
  nlohmann::json fap = nlohmann::json::object(), dominant = nlohmann::json::object();
  for (std::size_t f = 0; f < fap_s_.size(); ++f)
    fap[std::string(controller::fap_name(static_cast<controller::Fap>(f)))] = fap_s_[f];
  for (std::size_t b = 0; b < dominant_s_.size(); ++b)
    dominant[std::string(controller::behaviour_name(static_cast<controller::Behaviour>(b)))] =
        dominant_s_[b];
  // Mean hormone concentration of each gland over the robots' active ticks (the
  // constants of the "hormone modulation disabled" ablation are taken from it).
  nlohmann::json concentration = nlohmann::json::object();
  for (std::size_t g = 0; g < glands_.size() && g < concentration_sum_.size(); ++g)
    concentration[glands_[g]] =
        active_ticks_ > 0 ? concentration_sum_[g] / static_cast<double>(active_ticks_) : 0.0;
  return {
      {"collected", world.collected()},
      {"per_robot", per_robot},
      {"rubbish_total", world.scenario().rubbish_count},
      {"crashes", crashes},
      {"crashed_robots", crashed_robots},
      {"contacts", contacts},
      {"battery_empty", battery_empty},
      {"recharges", recharges},
      {"pickups", {{"succeeded", pickups_ok}, {"failed", pickups_failed}}},
      {"drops", {{"succeeded", drops_ok}, {"failed", drops_failed}}},
      {"distance_m", total_distance_m},
      {"distance_per_robot_m", distance},
      {"time_in_behaviour_s", fap},
      {"time_dominant_network_s", dominant},
      {"docked_s", docked_s_},
      {"beacon_on_s", beacon_s_},
      {"bin_entrance_carrying_s", entrance_carrying_s_},
      {"mean_concentration", concentration},
      {"mean_nearest_neighbour_m",
       nn_samples_ > 0 ? nlohmann::json(nn_sum_m_ / static_cast<double>(nn_samples_))
                       : nlohmann::json()},
      {"coverage_fraction",
       static_cast<double>(visited_count_) / static_cast<double>(visited_.size())},
      {"coverage_cell_m", cell_m_},
      {"series", series_},
  };
}

}  // namespace endoswarm::sim
