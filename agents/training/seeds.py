"""Which seeds are for what. Training, validation and test episodes never share a seed, so
a figure measured on test seeds says how a policy does on episodes it never saw."""

TRAIN_SEED_STRIDE = 1_000_000         # training episode seeds: seed * 10^6 + worker * 10^5 + k
TRAIN_FLOOR_SEED_BASE = 1_200_000_000  # the floors of random_floors (networks/random_floor.py): floor k has this + k
VALIDATION_SEED_BASE = 1_500_000_000  # greedy evaluations during training (model selection)
SPARE_VALIDATION_SEED_BASE = VALIDATION_SEED_BASE + 500_000  # validation seeds training never evaluates on
TEST_SEED_BASE = 2_000_000_000        # `agents.evaluate` and every study: never seen in training


def train_seed(cfg_seed: int, worker: int, k: int) -> int:
    return cfg_seed * TRAIN_SEED_STRIDE + worker * 100_000 + k
