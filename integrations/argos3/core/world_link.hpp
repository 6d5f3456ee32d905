// What the learner's controller and the world's loop functions share. On a real foot-bot the
// battery would be a sensor and a capture an event of the world; in ARGoS the loop functions keep
// both, and the controller spends and gains energy through this interface.
#pragma once

namespace baldwin {

// The payload every target's range-and-bearing device broadcasts (4 bytes).
enum PayloadByte { KIND, INDEX, STATE, COLOUR, PAYLOAD_BYTES };
enum TargetKind : unsigned char { PACK = 1, COLORBOT = 2 };
enum TargetState : unsigned char { INERT = 0, RECHARGING = 1, AVAILABLE = 2 };  // INERT: not of this environment

struct Body {
  double battery = 0.0;       // energy units; the world checks it for death at the end of every tick
  double outcome = 0.0;       // B: the running decision's energy terms before the clamp (Alg. 2 l.26)
  bool charge_motion = false; // this tick's action pays for the metres the next physics step drives
  long tick = 0;              // the world's tick; with `phase`, bookkeeping only: the learner never reads them
  int phase = 0;
  bool over = false;          // the lifetime has ended (death, its last tick, or a non-finite learner)
};

class World {
 public:
  virtual ~World() = default;
  virtual Body& body() = 0;
  // Captures target `index` (its payload's INDEX): deactivates it and returns the energy it gave,
  // already added to the battery (A: clamped at capacity; B: the rewarded or the wrong colour's units).
  virtual double capture(int index) = 0;
  // Ends the lifetime now: the learner's policy or TD error is no longer finite.
  virtual void stop_non_finite() = 0;
};

}  // namespace baldwin
