#include "controllers/learner_controller.h"

#include "params.h"

#include <cmath>

namespace baldwin {


namespace {
enum ActionA { SEARCH_A, WAIT_A, CAPTURE_A };
enum ActionB { SEARCH_B, CAPTURE_B };
// count columns (baldwin/sim/scenario_a.py, scenario_b.py COUNT_NAMES)
constexpr int A_CAPTURED = 3, A_PENALTY = 4, A_TICKS = 5, A_BETA = 8;
constexpr int B_TARGET = 2, B_CAPTURED = 5, B_PENALTY = 8, B_TICKS = 9, B_BETA = 11;
}  // namespace

void LearnerController::Init(argos::TConfigurationNode& node) {
  wheels_ = GetActuator<argos::CCI_DifferentialSteeringActuator>("differential_steering");
  rab_ = GetSensor<argos::CCI_RangeAndBearingSensor>("range_and_bearing");
  argos::TConfigurationNode& p = node;  // ARGoS hands the controller its <params>
  a_ = attribute<std::string>(p, "scenario") == "a";
  agent_ = std::make_unique<ActorCritic>(a_ ? LAYOUT_A : LAYOUT_B, list<double>(p, "genome"));
  stream_ = std::make_unique<SplitMix64>(stream_key(attribute<std::uint64_t>(p, "seed"), STREAM_POLICY));
  n_phases_ = attribute<int>(p, "phases");
  counts_.assign(n_phases_ * n_counts(), 0);
  ticks_per_second_ = attribute<double>(p, "ticks_per_second");
  step_counter_ = attribute<std::string>(p, "action_duration") == "step_counter";
  range_m_ = attribute<double>(p, "range_m");
  cone_rad_ = attribute<double>(p, "cone_half_angle_deg") * M_PI / 180.0;
  capacity_units_ = attribute<double>(p, "capacity_units");
  search_speed_m_s_ = attribute<double>(p, "search_wheel_speed_cm_s") / 100.0;
  forward_m_s_ = attribute<double>(p, "forward_speed_cm_s") / 100.0;
  steering_m_s_per_rad_ = attribute<double>(p, "steering_gain_cm_s_per_rad") / 100.0;
  capture_radius_m_ = attribute<double>(p, "capture_radius_m");
  capture_timeout_ticks_ = attribute<long>(p, "capture_timeout_ticks");
  capture_penalty_units_ = attribute<double>(p, "capture_penalty_units");
  energy_scale_units_ = attribute<double>(p, "energy_scale_units");
  if (a_) {
    search_ticks_ = attribute<long>(p, "search_ticks");
    search_cost_units_ = attribute<double>(p, "search_cost_per_tick");
    wait_max_ticks_ = attribute<long>(p, "wait_max_ticks");
    wait_cost_units_ = attribute<double>(p, "wait_cost_per_tick");
    wait_ends_in_range_ = attribute<std::string>(p, "wait_ends_on") == "range";
    recharging_in_distance_ = attribute<bool>(p, "recharging_packs_in_distance");
    reward_signal_ = attribute<std::string>(p, "reward_signal");
  } else {
    search_cost_units_ = attribute<double>(p, "search_cost_units");
    search_cost_per_tick_ = attribute<std::string>(p, "search_cost_per") == "tick";
    search_ends_after_turn_ = attribute<std::string>(p, "search_ends") == "after_turn";
    search_ticks_ = attribute<long>(p, "search_timeout_ticks");
    capture_nearest_ = attribute<std::string>(p, "capture_rule") == "nearest";
    reward_outcome_ = attribute<std::string>(p, "reward_mode") == "outcome";
    average_rate_ = attribute<double>(p, "average_rate");
    beta_input_ = attribute<std::string>(p, "beta_input");
  }
}

void LearnerController::attach(World* world) { world_ = world; }

// --- sensing ---------------------------------------------------------------------------------

void LearnerController::sense() {
  nearest_ = distance_seen_ = Sighting{};
  nearest_of_.fill(Sighting{});
  pack_in_range_ = false;
  for (const auto& packet : rab_->GetReadings()) {
    const argos::CByteArray& data = packet.Data;
    if (data.Size() < PAYLOAD_BYTES) continue;
    const double range = packet.Range / 100.0;  // the sensor reports centimetres
    const double bearing = packet.HorizontalBearing.GetValue();
    if (range >= range_m_) continue;
    const Sighting seen{data[INDEX], data[COLOUR], range, bearing};
    const bool available = data[STATE] == AVAILABLE, in_cone = std::fabs(bearing) <= cone_rad_;
    if (a_) {
      if (data[KIND] != PACK) continue;
      pack_in_range_ |= available;
      if (in_cone && available && (!nearest_.seen() || range < nearest_.range)) nearest_ = seen;
      if (in_cone && (available || (recharging_in_distance_ && data[STATE] == RECHARGING)) &&
          (!distance_seen_.seen() || range < distance_seen_.range))
        distance_seen_ = seen;
    } else {
      if (data[KIND] != COLORBOT || !available || !in_cone) continue;
      const int colour = seen.colour;
      if (colour < 0 || colour > 2) continue;
      if (!nearest_.seen() || range < nearest_.range) nearest_ = seen;
      if (!nearest_of_[colour].seen() || range < nearest_of_[colour].range) nearest_of_[colour] = seen;
    }
  }
  if (a_ && !recharging_in_distance_) distance_seen_ = nearest_;
  if (a_ && !wait_ends_in_range_) pack_in_range_ = false;
}

// A: bias, battery / MAX, distance to the nearest pack in view / range, 1 if none (3.1).
// B: bias, running average reward, 1 - d / range per colour, 0 if none in view (3.2).
std::vector<double> LearnerController::observation() const {
  if (a_) {
    const double distance = distance_seen_.seen() ? distance_seen_.range / range_m_ : 1.0;
    return {1.0, world_->body().battery / capacity_units_, distance};
  }
  std::vector<double> s{1.0, average_};
  for (const Sighting& seen : nearest_of_) s.push_back(seen.seen() ? 1.0 - seen.range / range_m_ : 0.0);
  return s;
}

// --- Algorithms 1 and 2 ------------------------------------------------------------------------

void LearnerController::ControlStep() {
  if (world_ == nullptr || world_->body().over) {
    wheels(0.0, 0.0);
    return;
  }
  sense();
  if (s_.empty()) s_ = observation();  // the first tick's state
  if (running_ && !ended_ && !a_ && action_ == SEARCH_B && search_ends_after_turn_ && nearest_of_[target_].seen())
    ended_ = true;  // B's SEARCH "after_turn": the turn left the prioritised colour in the cone
  if (running_ && ended_) {
    close();
    if (!learn()) return world_->stop_non_finite();
  }
  if (!running_ && !decide()) return world_->stop_non_finite();
  ended_ = act();
}

void LearnerController::close() {
  if (running_) counts_[action_phase_ * n_counts() + (a_ ? A_TICKS : B_TICKS) + action_] += action_ticks_;
  running_ = false;
}

// Alg. 1 l.3-7 / Alg. 2 l.3-8: sample the next decision from the softmax policy; false when the
// policy is not finite (its uniforms are drawn all the same, as the kernels draw them).
bool LearnerController::decide() {
  const Body& body = world_->body();
  int zone;
  if (a_) {
    policy_a_ = policy_a(*agent_, s_);
    const double u = stream_->uniform();
    if (!policy_a_.finite()) return false;
    action_ = sample(policy_a_.probs, u);
    target_ = -1;
    zone = agent_->beta_zone(s_[1]);
  } else {
    const double x = beta_input_b(beta_input_, average_, body.battery / capacity_units_);
    policy_b_ = policy_b(*agent_, s_, agent_->beta(x));
    const double u_action = stream_->uniform(), u_target = stream_->uniform();
    if (!policy_b_.finite()) return false;
    action_ = sample(policy_b_.p_action, u_action);
    target_ = sample(policy_b_.p_target, u_target);
    zone = agent_->beta_zone(x);
    count(B_TARGET + target_);
  }
  decisions_.push_back({body.tick, action_, target_});
  count((a_ ? A_BETA : B_BETA) + zone);
  count(action_);
  before_ = body.battery;
  world_->body().outcome = 0.0;
  action_phase_ = body.phase;
  action_ticks_ = 0;
  running_ = true;
  return true;
}

double LearnerController::duration_s() const {
  return static_cast<double>(step_counter_ ? action_ticks_ - 1 : action_ticks_) / ticks_per_second_;
}

// Alg. 1 l.20-24 / Alg. 2 l.26-28: the TD update of the decision that just ended.
bool LearnerController::learn() {
  const Body& body = world_->body();
  double reward;
  if (a_) {
    if (reward_signal_ == "change") {
      reward = (body.battery - before_) / energy_scale_units_;
    } else {
      const double level = body.battery / capacity_units_;
      reward = reward_signal_ == "level" ? level : level * duration_s();
    }
  } else {
    const double energy = reward_outcome_ ? body.outcome : body.battery - before_;
    reward = energy / energy_scale_units_;
    average_ += average_rate_ * (reward - average_);
  }
  const std::vector<double> s_next = observation();
  const bool finite = a_ ? learn_a(*agent_, s_, action_, policy_a_, reward, duration_s(), s_next)
                         : learn_b(*agent_, s_, action_, target_, policy_b_, reward, duration_s(), s_next);
  if (finite) s_ = s_next;
  return finite;
}

void LearnerController::wheels(double left_m_s, double right_m_s) {
  wheels_->SetLinearVelocity(left_m_s * 100.0, right_m_s * 100.0);  // the actuator takes cm/s
}

// Differential steering towards the target: a forward speed plus a turn proportional to its bearing.
void LearnerController::steer(const Sighting& seen) {
  const double turn = steering_m_s_per_rad_ * seen.bearing;
  wheels(forward_m_s_ - turn, forward_m_s_ + turn);
}

// One tick of the running action (Alg. 1 l.8-19, Alg. 2 l.9-22); the world charges CAPTURE's
// metres after the physics step has driven them.
bool LearnerController::act() {
  Body& body = world_->body();
  const long ticks = ++action_ticks_;
  bool ended;
  wheels(0.0, 0.0);
  body.charge_motion = false;
  if (a_) {
    if (action_ == SEARCH_A) {
      wheels(-search_speed_m_s_, search_speed_m_s_);
      body.battery -= search_cost_units_;
      ended = ticks >= search_ticks_;
    } else if (action_ == WAIT_A) {
      body.battery -= wait_cost_units_;
      ended = nearest_.seen() || pack_in_range_ || ticks >= wait_max_ticks_;
    } else {
      body.charge_motion = true;
      if (!nearest_.seen()) {
        if (ticks == 1) {
          body.battery -= capture_penalty_units_;
          count(A_PENALTY);
        }
        ended = true;
      } else if (nearest_.range <= capture_radius_m_) {
        world_->capture(nearest_.index);
        count(A_CAPTURED);
        ended = true;
      } else {
        steer(nearest_);
        ended = ticks >= capture_timeout_ticks_;
      }
    }
    return ended;
  }
  if (action_ == SEARCH_B) {
    if (ticks == 1 || search_cost_per_tick_) {
      body.battery -= search_cost_units_;
      body.outcome -= search_cost_units_;
    }
    if (nearest_of_[target_].seen() && !search_ends_after_turn_) {
      ended = true;
    } else {
      wheels(-search_speed_m_s_, search_speed_m_s_);
      ended = ticks >= search_ticks_;
    }
    return ended;
  }
  body.charge_motion = true;
  Sighting seen = nearest_of_[target_];
  if (capture_nearest_) seen = nearest_.colour == target_ ? nearest_ : Sighting{};  // the "nearest" capture rule
  if (!seen.seen()) {
    body.battery -= capture_penalty_units_;
    body.outcome -= capture_penalty_units_;
    count(B_PENALTY);
    ended = true;
  } else if (seen.range <= capture_radius_m_) {
    body.outcome += world_->capture(seen.index);
    count(B_CAPTURED + target_);
    ended = true;
  } else {
    steer(seen);
    ended = ticks >= capture_timeout_ticks_;
  }
  return ended;
}

}  // namespace baldwin

using namespace argos;  // the registration macro names ARGoS's base class unqualified
using baldwin::LearnerController;
REGISTER_CONTROLLER(LearnerController, "baldwin_learner_controller")
