// The thesis's learners (Online Robot Adaptation by Actor-Critic Reinforcement Learning, 3.1-3.2) in
// plain C++17, with no ARGoS dependency: the action-sampling stream, the genome layout, the tanh
// networks, the beta schedule, the softmax of eq. 3.1 and the TD updates of eqs. 1.4-1.5 and 3.3.
//
// Every formula evaluates in the same order as the project's Python reference
// (baldwin/reference/common.py), in double precision, so the two agree to the last bit wherever
// the C library's exp and pow agree with Python's (they are the same glibc functions here).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace baldwin {

// --- the random stream (baldwin/rng.py) ---------------------------------------------------
constexpr std::uint64_t GOLDEN_GAMMA = 0x9E3779B97F4A7C15ULL;
constexpr std::uint64_t STREAM_ARENA = 1, STREAM_POLICY = 2;

inline std::uint64_t mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// derive_key of rng.py for integer parts below 2^64 (simulation seeds and stream ids).
inline std::uint64_t derive_key(std::initializer_list<std::uint64_t> parts) {
  std::uint64_t key = 0;
  for (std::uint64_t part : parts) key = mix64(key + GOLDEN_GAMMA + part);
  return key;
}

inline std::uint64_t stream_key(std::uint64_t seed, std::uint64_t stream) { return derive_key({seed, stream}); }

// SplitMix64, one uniform in [0, 1) per draw: 53 bits of the mixed state.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t key) : state_(key) {}
  double uniform() {
    state_ += GOLDEN_GAMMA;
    return static_cast<double>(mix64(state_) >> 11) * 0x1.0p-53;
  }

 private:
  std::uint64_t state_;
};

// --- the genome (baldwin/config/genome.py) ---------------------------------------------
constexpr int MAX_HIDDEN = 5;
enum Meta { ALPHA1, ALPHA2, P1, P2, GAMMA, EN1, EN2, BETA1, BETA2, BETA3, ACTOR_HIDDEN, CRITIC_HIDDEN, N_META };

// Block offsets of a flat genome row: meta-genes, actor_linear, actor_w1, actor_w2, critic_linear,
// critic_w1, critic_w2, weights stored for the largest architecture.
struct Layout {
  int n_state, n_out;
  int actor_linear() const { return N_META; }
  int actor_w1() const { return actor_linear() + n_out * n_state; }
  int actor_w2() const { return actor_w1() + MAX_HIDDEN * n_state; }
  int critic_linear() const { return actor_w2() + n_out * MAX_HIDDEN; }
  int critic_w1() const { return critic_linear() + n_state; }
  int critic_w2() const { return critic_w1() + MAX_HIDDEN * n_state; }
  int size() const { return critic_w2() + MAX_HIDDEN; }
};
constexpr Layout LAYOUT_A{3, 3};  // state: bias, battery, distance; actions SEARCH WAIT CAPTURE
constexpr Layout LAYOUT_B{5, 5};  // state: bias, average reward, 3 colours; 2 action + 3 target logits

// --- networks (3.1) ------------------------------------------------------------------------
// tanh as the kernels compute it (baldwin/learn/network.py): Cephes' rational form near 0, else
// through one exp.
inline double tanh_(double x) {
  if (-0.625 < x && x < 0.625) {
    const double z = x * x;
    const double p = ((-9.64399179425052238628e-1 * z + -9.92877231001918586564e1) * z + -1.61468768441708447952e3);
    const double q = (((z + 1.12811678491632931402e2) * z + 2.23548839060100448583e3) * z + 4.84406305325125486048e3);
    return x + x * z * p / q;
  }
  return 1.0 - 2.0 / (std::exp(2.0 * x) + 1.0);
}

inline double dot(const double* a, const std::vector<double>& b, int n) {
  double total = 0.0;
  for (int i = 0; i < n; ++i) total += a[i] * b[i];
  return total;
}

// A linear map, or one tanh hidden layer; weights row-major as in the genome.
class TanhNet {
 public:
  TanhNet(int n_in, int n_out, int n_hidden, const double* linear, const double* w1, const double* w2)
      : n_in_(n_in), n_out_(n_out), n_hidden_(n_hidden), linear_(linear, linear + n_out * n_in),
        w1_(w1, w1 + MAX_HIDDEN * n_in), w2_(w2, w2 + n_out * MAX_HIDDEN) {}

  // outputs, and the hidden activations into `hidden` (empty for a linear map)
  std::vector<double> forward(const std::vector<double>& s, std::vector<double>& hidden) const {
    std::vector<double> out(n_out_);
    hidden.assign(n_hidden_, 0.0);
    if (n_hidden_ == 0) {
      for (int o = 0; o < n_out_; ++o) out[o] = dot(&linear_[o * n_in_], s, n_in_);
      return out;
    }
    for (int j = 0; j < n_hidden_; ++j) hidden[j] = tanh_(dot(&w1_[j * n_in_], s, n_in_));
    for (int o = 0; o < n_out_; ++o) out[o] = dot(&w2_[o * MAX_HIDDEN], hidden, n_hidden_);
    return out;
  }

  // A gradient step raising outputs . grads, back-propagated through tanh (3.1.1).
  void learn(const std::vector<double>& s, const std::vector<double>& hidden, const std::vector<double>& grads,
             double lr_hidden, double lr_out) {
    if (n_hidden_ == 0) {
      for (int o = 0; o < n_out_; ++o)
        for (int i = 0; i < n_in_; ++i) linear_[o * n_in_ + i] += lr_out * grads[o] * s[i];
      return;
    }
    for (int j = 0; j < n_hidden_; ++j) {
      double back = 0.0;
      for (int o = 0; o < n_out_; ++o) back += grads[o] * w2_[o * MAX_HIDDEN + j];
      back = back * (1.0 - hidden[j] * hidden[j]);
      for (int o = 0; o < n_out_; ++o) w2_[o * MAX_HIDDEN + j] += lr_out * grads[o] * hidden[j];
      for (int i = 0; i < n_in_; ++i) w1_[j * n_in_ + i] += lr_hidden * back * s[i];
    }
  }

  // every weight, in genome order (linear, w1, w2), for the equivalence tests
  std::vector<double> weights() const {
    std::vector<double> all(linear_);
    all.insert(all.end(), w1_.begin(), w1_.end());
    all.insert(all.end(), w2_.begin(), w2_.end());
    return all;
  }

 private:
  int n_in_, n_out_, n_hidden_;
  std::vector<double> linear_, w1_, w2_;
};

// exp(beta P_a) / sum_j exp(beta P_j), shifted by the max (eq. 3.1); empty if not finite.
inline std::vector<double> softmax(const double* logits, int n, double beta) {
  std::vector<double> e(n);
  double top = -std::numeric_limits<double>::infinity();
  for (int a = 0; a < n; ++a) {
    e[a] = beta * logits[a];
    if (e[a] > top) top = e[a];
  }
  double total = 0.0;
  for (int a = 0; a < n; ++a) {
    e[a] = std::exp(e[a] - top);
    total += e[a];
  }
  if (!(total >= 1.0 && total < std::numeric_limits<double>::infinity())) return {};
  const double inverse = 1.0 / total;
  for (double& p : e) p = p * inverse;
  return e;
}

// The first action whose cumulative probability exceeds u.
inline int sample(const std::vector<double>& probs, double u) {
  double cumulative = 0.0;
  const int last = static_cast<int>(probs.size()) - 1;
  for (int a = 0; a < last; ++a) {
    cumulative += probs[a];
    if (u < cumulative) return a;
  }
  return last;
}

// --- the actor-critic (3.1, 3.2) -----------------------------------------------------------
class ActorCritic {
 public:
  ActorCritic(const Layout& layout, const std::vector<double>& genome)
      : layout_(layout), meta_(genome.begin(), genome.begin() + N_META),
        actor_(layout.n_state, layout.n_out, static_cast<int>(genome[ACTOR_HIDDEN]), &genome[layout.actor_linear()],
               &genome[layout.actor_w1()], &genome[layout.actor_w2()]),
        critic_(layout.n_state, 1, static_cast<int>(genome[CRITIC_HIDDEN]), &genome[layout.critic_linear()],
                &genome[layout.critic_w1()], &genome[layout.critic_w2()]) {
    if (static_cast<int>(genome.size()) != layout.size())
      throw std::invalid_argument("genome has " + std::to_string(genome.size()) + " genes, the layout " +
                                  std::to_string(layout.size()));
  }

  double meta(Meta m) const { return meta_[m]; }

  // beta1 at 0, beta2 at en1, beta3 from en2, linear in between (3.1.1, 3.2)
  double beta(double x) const {
    const double en1 = meta_[EN1], en2 = meta_[EN2], b1 = meta_[BETA1], b2 = meta_[BETA2], b3 = meta_[BETA3];
    if (x <= en1) return b1 + (b2 - b1) * (x / en1);
    if (x <= en2) return b2 + (b3 - b2) * ((x - en1) / (en2 - en1));
    return b3;
  }

  // the counter of the schedule's segment x falls in: 0 up to en1, 1 up to en2, 2 above
  int beta_zone(double x) const { return x <= meta_[EN1] ? 0 : x <= meta_[EN2] ? 1 : 2; }

  std::vector<double> logits(const std::vector<double>& s, std::vector<double>& hidden) const {
    return actor_.forward(s, hidden);
  }

  double value(const std::vector<double>& s) const {
    std::vector<double> hidden;
    return critic_.forward(s, hidden)[0];
  }

  // delta = r + gamma^dt V(s') - V(s) (eq. 1.4) with the current weights, then the critic's step
  // (eq. 1.5) and the actor's along `grads_of(delta)`; false (and nothing learned) if delta is not finite.
  template <class Grads>
  bool learn(const std::vector<double>& s, const std::vector<double>& actor_hidden, double reward, double duration_s,
             const std::vector<double>& s_next, Grads grads_of) {
    std::vector<double> critic_hidden;
    const double v_next = critic_.forward(s_next, critic_hidden)[0];
    const double v = critic_.forward(s, critic_hidden)[0];
    last_delta = reward + std::pow(meta_[GAMMA], duration_s) * v_next - v;
    if (!std::isfinite(last_delta)) return false;
    critic_.learn(s, critic_hidden, {last_delta}, meta_[P1], meta_[P2]);
    actor_.learn(s, actor_hidden, grads_of(last_delta), meta_[ALPHA1], meta_[ALPHA2]);
    return true;
  }

  std::vector<double> actor_weights() const { return actor_.weights(); }
  std::vector<double> critic_weights() const { return critic_.weights(); }
  double last_delta = 0.0;

 private:
  Layout layout_;
  std::vector<double> meta_;
  TanhNet actor_, critic_;
};

// Model A (3.1): P(a|s) over SEARCH, WAIT, CAPTURE with beta from the battery input s[1].
struct PolicyA {
  std::vector<double> probs, hidden;
  bool finite() const { return !probs.empty(); }
};

inline PolicyA policy_a(const ActorCritic& agent, const std::vector<double>& s) {
  PolicyA p;
  const std::vector<double> logits = agent.logits(s, p.hidden);
  p.probs = softmax(logits.data(), 3, agent.beta(s[1]));
  return p;
}

inline bool learn_a(ActorCritic& agent, const std::vector<double>& s, int action, const PolicyA& p, double reward,
                    double duration_s, const std::vector<double>& s_next) {
  return agent.learn(s, p.hidden, reward, duration_s, s_next, [&](double delta) {
    std::vector<double> grads(3);
    for (int a = 0; a < 3; ++a) grads[a] = delta * ((a == action ? 1.0 : 0.0) - p.probs[a]);
    return grads;
  });
}

// Model B (3.2): an action head (SEARCH, CAPTURE: logits 0-1) and a target head (YELLOW, RED,
// GREEN: logits 2-4) sharing one beta.
struct PolicyB {
  std::vector<double> p_action, p_target, hidden;
  bool finite() const { return !p_action.empty() && !p_target.empty(); }
};

inline PolicyB policy_b(const ActorCritic& agent, const std::vector<double>& s, double beta) {
  PolicyB p;
  const std::vector<double> logits = agent.logits(s, p.hidden);
  p.p_action = softmax(logits.data(), 2, beta);
  p.p_target = softmax(logits.data() + 2, 3, beta);
  return p;
}

// eq. 3.3: the target head learns from CAPTURE decisions only.
inline bool learn_b(ActorCritic& agent, const std::vector<double>& s, int action, int target, const PolicyB& p,
                    double reward, double duration_s, const std::vector<double>& s_next) {
  constexpr int CAPTURE_B = 1;
  return agent.learn(s, p.hidden, reward, duration_s, s_next, [&](double delta) {
    std::vector<double> grads(5, 0.0);
    for (int a = 0; a < 2; ++a) grads[a] = delta * ((a == action ? 1.0 : 0.0) - p.p_action[a]);
    if (action == CAPTURE_B)
      for (int t = 0; t < 3; ++t) grads[2 + t] = delta * ((t == target ? 1.0 : 0.0) - p.p_target[t]);
    return grads;
  });
}

// What B's beta schedule compares with (learner.beta_input): P of eq. 3.2 ("performance"), the
// normalised performance ("performance_norm"), or battery / capacity ("energy").
inline double beta_input_b(const std::string& input, double average_reward, double battery_fraction) {
  if (input == "energy") return battery_fraction;
  const double clamped = average_reward < -0.5 ? -0.5 : average_reward > 2.5 ? 2.5 : average_reward;
  const double normalised = (clamped + 0.5) / 3.0;
  return input == "performance_norm" ? normalised : 0.01 + normalised * 9.99;
}

}  // namespace baldwin
