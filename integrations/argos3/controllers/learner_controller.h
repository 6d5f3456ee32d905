// The foot-bot controller of the thesis's learner: Algorithm 1 (Scenario A) or Algorithm 2
// (Scenario B), tick by tick, with the differential-steering actuator and the range-and-bearing
// sensor filtered to the forward cone (2.2.1). The learner itself is core/learner.hpp.
#pragma once

#include <argos3/core/control_interface/ci_controller.h>
#include <argos3/plugins/robots/generic/control_interface/ci_differential_steering_actuator.h>
#include <argos3/plugins/robots/generic/control_interface/ci_range_and_bearing_sensor.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "core/learner.hpp"
#include "core/world_link.hpp"

namespace baldwin {

// A target in view: its payload index, centre-to-centre range (m) and bearing (rad).
struct Sighting {
  int index = -1, colour = -1;
  double range = 0.0, bearing = 0.0;
  bool seen() const { return index >= 0; }
};

class LearnerController : public argos::CCI_Controller {
 public:
  void Init(argos::TConfigurationNode& node) override;
  void ControlStep() override;
  void Reset() override {}
  void Destroy() override {}

  void attach(World* world);  // by the loop functions, before the first step
  void close();               // ends the running decision, counting its ticks (the world calls it when the lifetime ends)
  const std::vector<long>& counts() const { return counts_; }  // (phase, column) row-major
  int n_counts() const { return a_ ? 11 : 14; }
  const std::vector<std::array<long, 3>>& decisions() const { return decisions_; }

 private:
  void sense();
  std::vector<double> observation() const;
  bool decide();
  bool learn();
  bool act();  // one tick of the running action; true when it ended
  void count(int column, long by = 1) { counts_[world_->body().phase * n_counts() + column] += by; }
  double duration_s() const;
  void wheels(double left_m_s, double right_m_s);
  void steer(const Sighting& seen);

  argos::CCI_DifferentialSteeringActuator* wheels_ = nullptr;
  argos::CCI_RangeAndBearingSensor* rab_ = nullptr;
  World* world_ = nullptr;
  bool a_ = true;
  std::unique_ptr<ActorCritic> agent_;
  std::unique_ptr<SplitMix64> stream_;

  // constants from the scenario config (units in the names)
  double ticks_per_second_ = 2, range_m_ = 3, cone_rad_ = 0, capacity_units_ = 1, search_speed_m_s_ = 0;
  double forward_m_s_ = 0, steering_m_s_per_rad_ = 0, capture_radius_m_ = 0, capture_penalty_units_ = 0;
  double energy_scale_units_ = 1, search_cost_units_ = 0, wait_cost_units_ = 0, average_rate_ = 0;
  long capture_timeout_ticks_ = 0, search_ticks_ = 0, wait_max_ticks_ = 0;
  bool step_counter_ = false, wait_ends_in_range_ = false, recharging_in_distance_ = false;
  bool search_cost_per_tick_ = false, search_ends_after_turn_ = false, capture_nearest_ = false;
  bool reward_outcome_ = true;
  std::string reward_signal_ = "change", beta_input_ = "performance";
  int n_phases_ = 1;

  // this tick's readings
  Sighting nearest_, distance_seen_;            // A: nearest available pack; the one s[2] reads
  bool pack_in_range_ = false;                  // A: an available pack anywhere in range
  std::array<Sighting, 3> nearest_of_;          // B: nearest of each colour (nearest_ is the nearest of all)

  // the running decision
  std::vector<double> s_;
  PolicyA policy_a_;
  PolicyB policy_b_;
  double average_ = 0.0, before_ = 0.0;
  int action_ = 0, target_ = 0, action_phase_ = 0;
  long action_ticks_ = 0;
  bool running_ = false, ended_ = false;
  std::vector<long> counts_;
  std::vector<std::array<long, 3>> decisions_;  // (start tick, action, target; -1 in A)
};

}  // namespace baldwin
