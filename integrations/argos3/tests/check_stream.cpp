// Prints a simulation seed's stream keys and the first draws of its action-sampling stream, for the
// equivalence test against baldwin.rng (tests/test_argos_learner.py). Needs no ARGoS:
//   g++ -std=c++17 -O2 -ffp-contract=off -I integrations/argos3 check_stream.cpp -o check_stream
// stdin: seed n
// stdout, one value a line: stream_key(seed, STREAM_POLICY), stream_key(seed, STREAM_ARENA) (unsigned
// decimals), then the first n uniforms of SplitMix64(stream_key(seed, STREAM_POLICY)) (%.17g).
#include <cinttypes>
#include <cstdio>
#include <iostream>

#include "core/learner.hpp"

int main() {
  std::uint64_t seed = 0;
  int n = 0;
  std::cin >> seed >> n;
  if (!std::cin) {
    std::fprintf(stderr, "check_stream: expected 'seed n' on stdin\n");
    return 2;
  }
  const std::uint64_t policy = baldwin::stream_key(seed, baldwin::STREAM_POLICY);
  std::printf("%" PRIu64 "\n%" PRIu64 "\n", policy, baldwin::stream_key(seed, baldwin::STREAM_ARENA));
  baldwin::SplitMix64 stream(policy);
  for (int i = 0; i < n; ++i) std::printf("%.17g\n", stream.uniform());
  return 0;
}
