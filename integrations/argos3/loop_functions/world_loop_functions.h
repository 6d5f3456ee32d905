// The world of either scenario as ARGoS loop functions: the targets' activation and reactivation,
// the phase schedule, the battery (its costs, capture gains and clamp), the death check, and one
// JSON result per run (the raw outputs the project's lifetime kernels return; baldwin/argos builds
// the fitness of eqs. 2.1-2.4 from them with the same code as `baldwin simulate`).
#pragma once

#include <argos3/core/simulator/loop_functions.h>
#include <argos3/plugins/robots/foot-bot/simulator/footbot_entity.h>

#include <array>
#include <string>
#include <vector>

#include "controllers/learner_controller.h"
#include "core/world_link.hpp"

namespace baldwin {

class WorldLoopFunctions : public argos::CLoopFunctions, public World {
 public:
  void Init(argos::TConfigurationNode& node) override;
  void PreStep() override;
  bool IsExperimentFinished() override { return body_.over; }
  void PostExperiment() override;

  Body& body() override { return body_; }
  double capture(int index) override;
  void stop_non_finite() override;

 private:
  struct Target {
    argos::CFootBotEntity* bot;
    double x, y;            // where it stands (m)
    std::vector<int> envs;  // A: the environments in which it is active
    int colour;             // B: index into YELLOW, RED, GREEN
    bool active = false;
    long ready_tick = 0;
  };

  void end_tick();
  void start_tick();
  void finish();
  int phase_at(long tick) const;
  bool of_env(const Target& t, int env) const;
  argos::CVector3 learner_position() const;

  bool a_ = true, started_ = false, died_ = false, non_finite_ = false, written_ = false;
  argos::CFootBotEntity* learner_ = nullptr;
  LearnerController* controller_ = nullptr;
  std::vector<Target> targets_;
  std::vector<long> phase_starts_;
  std::vector<int> phase_envs_;
  long lifetime_ticks_ = 0, bot_reactivation_ticks_ = 0;
  double capacity_units_ = 0, capture_gain_units_ = 0, bot_movement_cost_per_m_ = 0;
  std::vector<double> movement_cost_per_m_, correct_units_, wrong_units_;  // per environment
  std::vector<long> reactivation_ticks_;                                   // per environment (A)
  std::vector<int> rewarded_colour_;                                       // per environment (B)
  int packs_phase_ = -1;
  double battery_sum_ = 0, last_x_ = 0, last_y_ = 0, targets_moved_max_m_ = 0;
  std::vector<double> phase_battery_;
  long pose_every_ticks_ = 0;                  // the learner's pose is sampled every so many ticks
  std::vector<std::array<double, 4>> poses_;   // (tick, x, y, yaw) after the tick
  std::string output_;
  Body body_;
};

}  // namespace baldwin
