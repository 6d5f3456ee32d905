"""The genome layout's former home, kept so `from baldwin.evolve.genome import LAYOUT_A` still works.

The layout lives in `baldwin.config.genome` (below the learner, which reads it); import it from there."""

from baldwin.config.genome import *  # noqa: F401,F403
from baldwin.config.genome import (  # noqa: F401
    ACTOR_HIDDEN, ALPHA1, ALPHA2, BETA1, BETA2, BETA3, CRITIC_HIDDEN, EN1, EN2, GAMMA, LAYOUT_A, LAYOUT_B, LAYOUTS,
    MAX_GENOME_FILE_BYTES, MAX_HIDDEN, N_META, P1, P2, Block, GenomeLayout, load_genome, read_genome_json,
)
