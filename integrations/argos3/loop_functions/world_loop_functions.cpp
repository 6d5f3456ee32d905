#include "loop_functions/world_loop_functions.h"

#include "params.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <argos3/core/simulator/simulator.h>
#include <argos3/plugins/simulator/entities/rab_equipped_entity.h>
#include <argos3/plugins/simulator/media/rab_medium.h>

namespace baldwin {

using argos::CARGoSException;  // THROW_ARGOSEXCEPTION names it unqualified
using argos::CVector3;

void WorldLoopFunctions::Init(argos::TConfigurationNode& node) {
  argos::TConfigurationNode& w = argos::GetNode(node, "world");
  a_ = attribute<std::string>(w, "scenario") == "a";
  lifetime_ticks_ = attribute<long>(w, "lifetime_ticks");
  phase_starts_ = list<long>(w, "phase_starts");
  phase_envs_ = list<int>(w, "phase_envs");
  capacity_units_ = attribute<double>(w, "capacity_units");
  body_.battery = attribute<double>(w, "initial_units");
  output_ = attribute<std::string>(w, "output");
  pose_every_ticks_ = attribute<long>(w, "pose_every_ticks");
  if (a_) {
    capture_gain_units_ = attribute<double>(w, "capture_gain_units");
    movement_cost_per_m_ = list<double>(w, "movement_cost_per_m");
    reactivation_ticks_ = list<long>(w, "reactivation_ticks");
  } else {
    bot_movement_cost_per_m_ = attribute<double>(w, "movement_cost_per_m");
    bot_reactivation_ticks_ = attribute<long>(w, "reactivation_ticks");
    correct_units_ = list<double>(w, "correct_units");
    wrong_units_ = list<double>(w, "wrong_units");
    rewarded_colour_ = list<int>(w, "rewarded_colour");
  }
  phase_battery_.assign(phase_starts_.size(), 0.0);
  learner_ = &dynamic_cast<argos::CFootBotEntity&>(GetSpace().GetEntity(attribute<std::string>(w, "learner")));
  controller_ = &dynamic_cast<LearnerController&>(learner_->GetControllableEntity().GetController());
  controller_->attach(this);
  // a target has no range-and-bearing sensor or actuator of its own to put its device in the medium
  argos::CRABMedium& medium = argos::CSimulator::GetInstance().GetMedium<argos::CRABMedium>(attribute<std::string>(w, "medium"));
  argos::TConfigurationNodeIterator it("target");
  for (it = it.begin(&node); it != it.end(); ++it) {
    argos::TConfigurationNode& t = *it;
    Target target{&dynamic_cast<argos::CFootBotEntity&>(GetSpace().GetEntity(attribute<std::string>(t, "id"))),
                  attribute<double>(t, "x"), attribute<double>(t, "y"), list<int>(t, "envs"),
                  attribute<int>(t, "colour")};
    // A's packs wait outside the learner's physics engine and move into place here, inside the
    // engine of their own, so the learner drives over them as it does in the project's world
    argos::CEmbodiedEntity& body = target.bot->GetEmbodiedEntity();
    const CVector3 at(target.x, target.y, 0.0);
    if ((body.GetOriginAnchor().Position - at).Length() > 1e-12 &&
        !body.MoveTo(at, body.GetOriginAnchor().Orientation))
      THROW_ARGOSEXCEPTION("target \"" << target.bot->GetId() << "\" cannot stand at " << at);
    argos::CRABEquippedEntity& rab = target.bot->GetRABEquippedEntity();
    rab.SetMedium(medium);
    rab.Enable();
    targets_.push_back(target);
  }
  if (targets_.size() > 255) THROW_ARGOSEXCEPTION("at most 255 targets fit the payload's index byte");
  const CVector3 start = learner_position();
  last_x_ = start.GetX();
  last_y_ = start.GetY();
}

CVector3 WorldLoopFunctions::learner_position() const {
  return learner_->GetEmbodiedEntity().GetOriginAnchor().Position;
}

int WorldLoopFunctions::phase_at(long tick) const {
  int phase = 0;
  while (phase + 1 < static_cast<int>(phase_starts_.size()) && phase_starts_[phase + 1] <= tick) ++phase;
  return phase;
}

bool WorldLoopFunctions::of_env(const Target& t, int env) const {
  return std::find(t.envs.begin(), t.envs.end(), env) != t.envs.end();
}

// Before the controllers sense: close the tick the last physics step ended (its CAPTURE metres,
// the death check), then open the next one.
void WorldLoopFunctions::PreStep() {
  if (body_.over) return;
  if (started_) end_tick();
  started_ = true;
  if (!body_.over) start_tick();
}

void WorldLoopFunctions::end_tick() {
  const CVector3 at = learner_position();
  const double dx = at.GetX() - last_x_, dy = at.GetY() - last_y_;
  last_x_ = at.GetX();
  last_y_ = at.GetY();
  if (body_.charge_motion) {  // metres driven while capturing, at the environment's cost
    const double per_m = a_ ? movement_cost_per_m_[phase_envs_[body_.phase]] : bot_movement_cost_per_m_;
    const double cost = per_m * std::sqrt(dx * dx + dy * dy);
    body_.battery -= cost;
    body_.outcome -= cost;
  }
  if (!a_ && body_.battery > 0.0) phase_battery_[body_.phase] += body_.battery;
  for (const Target& t : targets_) {
    const CVector3& p = t.bot->GetEmbodiedEntity().GetOriginAnchor().Position;
    targets_moved_max_m_ = std::max(targets_moved_max_m_, std::hypot(p.GetX() - t.x, p.GetY() - t.y));
  }
  body_.tick += 1;
  if (pose_every_ticks_ > 0 && body_.tick % pose_every_ticks_ == 0) {
    argos::CRadians yaw, pitch, roll;
    learner_->GetEmbodiedEntity().GetOriginAnchor().Orientation.ToEulerAngles(yaw, pitch, roll);
    poses_.push_back({static_cast<double>(body_.tick), at.GetX(), at.GetY(), yaw.GetValue()});
  }
  if (body_.battery <= 0.0) {
    body_.battery = 0.0;
    died_ = true;
    body_.over = true;
  } else {
    battery_sum_ += body_.battery;
  }
  if (body_.tick >= lifetime_ticks_) body_.over = true;
  if (body_.over) finish();
}

// The phase switch, reactivation, and what every target broadcasts this tick.
void WorldLoopFunctions::start_tick() {
  const int phase = phase_at(body_.tick), env = phase_envs_[phase];
  body_.phase = phase;
  if (a_ && phase != packs_phase_) {  // a new environment: its packs are all available again
    packs_phase_ = phase;
    for (Target& t : targets_) {
      t.active = of_env(t, env);
      t.ready_tick = 0;
    }
  }
  for (Target& t : targets_) {
    if (!t.active && (!a_ || of_env(t, env)) && t.ready_tick <= body_.tick) t.active = true;
    argos::CByteArray payload(PAYLOAD_BYTES, 0);
    payload[KIND] = a_ ? PACK : COLORBOT;
    payload[INDEX] = static_cast<unsigned char>(&t - targets_.data());
    payload[STATE] = t.active ? AVAILABLE : (a_ && of_env(t, env)) || !a_ ? RECHARGING : INERT;
    payload[COLOUR] = static_cast<unsigned char>(t.colour);
    t.bot->GetRABEquippedEntity().SetData(payload);
  }
}

double WorldLoopFunctions::capture(int index) {
  Target& t = targets_.at(index);
  const int env = phase_envs_[body_.phase];
  const double gain = a_ ? capture_gain_units_ : t.colour == rewarded_colour_[env] ? correct_units_[env]
                                                                                   : wrong_units_[env];
  body_.battery = std::min(capacity_units_, body_.battery + gain);
  t.active = false;
  t.ready_tick = body_.tick + (a_ ? reactivation_ticks_[env] : bot_reactivation_ticks_);
  return gain;
}

void WorldLoopFunctions::stop_non_finite() {
  non_finite_ = true;
  body_.over = true;
  finish();
}

void WorldLoopFunctions::finish() { controller_->close(); }

void WorldLoopFunctions::PostExperiment() {
  if (written_) return;
  written_ = true;
  FILE* out = std::fopen(output_.c_str(), "w");
  if (out == nullptr) THROW_ARGOSEXCEPTION("cannot write the result to " << output_);
  std::fprintf(out, "{\"ticks\": %ld, \"died\": %s, \"non_finite\": %s, \"battery_sum\": %.17g, \"battery\": %.17g",
               body_.tick, died_ ? "true" : "false", non_finite_ ? "true" : "false", battery_sum_, body_.battery);
  const std::vector<long>& counts = controller_->counts();
  const int n = controller_->n_counts();
  std::fprintf(out, ", \"counts\": [");
  for (size_t phase = 0; phase < phase_starts_.size(); ++phase) {
    std::fprintf(out, "%s[", phase ? ", " : "");
    for (int c = 0; c < n; ++c) std::fprintf(out, "%s%ld", c ? ", " : "", counts[phase * n + c]);
    std::fprintf(out, "]");
  }
  std::fprintf(out, "], \"phase_battery\": [");
  for (size_t phase = 0; phase < phase_battery_.size(); ++phase)
    std::fprintf(out, "%s%.17g", phase ? ", " : "", phase_battery_[phase]);
  std::fprintf(out, "], \"decisions\": [");
  const auto& decisions = controller_->decisions();
  for (size_t i = 0; i < decisions.size(); ++i)
    std::fprintf(out, "%s[%ld, %ld, %ld]", i ? ", " : "", decisions[i][0], decisions[i][1], decisions[i][2]);
  std::fprintf(out, "], \"poses\": [");
  for (size_t i = 0; i < poses_.size(); ++i)
    std::fprintf(out, "%s[%.0f, %.17g, %.17g, %.17g]", i ? ", " : "", poses_[i][0], poses_[i][1], poses_[i][2], poses_[i][3]);
  std::fprintf(out, "], \"targets_moved_max_m\": %.17g}\n", targets_moved_max_m_);
  std::fclose(out);
}

}  // namespace baldwin

using namespace argos;  // the registration macro names ARGoS's base class unqualified
using baldwin::WorldLoopFunctions;
REGISTER_LOOP_FUNCTIONS(WorldLoopFunctions, "baldwin_world_loop_functions")
