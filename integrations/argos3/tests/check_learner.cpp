// Replays recorded learning steps through the C++ learner and prints what it computes, for the
// equivalence test against the Python reference (tests/test_argos_learner.py). Needs no ARGoS:
//   g++ -std=c++17 -O2 -ffp-contract=off -I integrations/argos3 check_learner.cpp -o check_learner
// stdin, whitespace-separated:
//   a|b  n_genes  genes...  n_steps  then per step:
//     A: s[3] action reward duration_s s_next[3]
//     B: beta_input s[5] action target reward duration_s s_next[5]
// stdout, one line per step: beta, probabilities, V(s), delta, actor weights, critic weights
// (%.17g), or "nonfinite" where the policy or the TD error is not finite (the lifetime ends there).
#include <cstdio>
#include <iostream>

#include "core/learner.hpp"

using baldwin::ActorCritic;

static std::vector<double> read(int n) {
  std::vector<double> v(n);
  for (double& x : v) std::cin >> x;
  return v;
}

static void print(const std::vector<double>& values) {
  for (double v : values) std::printf(" %.17g", v);
}

int main() {
  std::string scenario;
  int n_genes = 0, n_steps = 0;
  std::cin >> scenario >> n_genes;
  const std::vector<double> genome = read(n_genes);
  const bool a = scenario == "a";
  ActorCritic agent(a ? baldwin::LAYOUT_A : baldwin::LAYOUT_B, genome);
  std::cin >> n_steps;
  for (int step = 0; step < n_steps; ++step) {
    double beta_x = 0.0;
    if (!a) std::cin >> beta_x;
    const std::vector<double> s = read(a ? 3 : 5);
    int action = 0, target = 0;
    double reward = 0.0, duration = 0.0;
    std::cin >> action;
    if (!a) std::cin >> target;
    std::cin >> reward >> duration;
    const std::vector<double> s_next = read(a ? 3 : 5);
    if (!std::cin) {
      std::fprintf(stderr, "check_learner: input ends inside step %d\n", step);
      return 2;
    }
    const double beta = agent.beta(a ? s[1] : beta_x);
    const double value = agent.value(s);
    std::vector<double> probs;
    bool finite;
    if (a) {
      const baldwin::PolicyA p = baldwin::policy_a(agent, s);
      finite = p.finite() && baldwin::learn_a(agent, s, action, p, reward, duration, s_next);
      probs = p.probs;
    } else {
      const baldwin::PolicyB p = baldwin::policy_b(agent, s, beta);
      finite = p.finite() && baldwin::learn_b(agent, s, action, target, p, reward, duration, s_next);
      probs = p.p_action;
      probs.insert(probs.end(), p.p_target.begin(), p.p_target.end());
    }
    if (!finite) {
      std::printf("nonfinite\n");
      return 0;
    }
    std::printf("%.17g", beta);
    print(probs);
    std::printf(" %.17g %.17g", value, agent.last_delta);
    print(agent.actor_weights());
    print(agent.critic_weights());
    std::printf("\n");
  }
  return 0;
}
