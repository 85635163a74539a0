# Every target runs inside .venv, which `make setup` creates once (and again only when
# pyproject.toml changes).
PYTHON ?= python3.11
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
LAYOUT ?= paper

ALGO   ?= ddqn
ROBOTS ?= 8
WORKERS ?= 0
EPISODES ?=
ARGS   ?=
PRETRAINED_RUN := runs/pretrained-ddqn-paper
SHIELD_RUNS := runs/pretrained-ddqn-shield

.PHONY: setup demo test net net-edit bench clean train eval pretrained pretrained-eval pretrained-shield experiments report soak animate compare shield gui bottlenecks unseen

setup: $(STAMP)

$(STAMP): pyproject.toml
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	@touch $(STAMP)

demo: $(STAMP)
	$(PY) -m agents.demo --layout $(LAYOUT) $(ARGS)

# Train a learner: make train ALGO=ddqn ROBOTS=8 [WORKERS=2] [EPISODES=200] [ARGS="--set lr=0.0005"]
train: $(STAMP)
	$(PY) -m agents.train --algo $(ALGO) --robots $(ROBOTS) --workers $(WORKERS) $(if $(EPISODES),--episodes $(EPISODES)) $(ARGS)

# Greedy evaluation on unseen seeds: make eval CHECKPOINT=runs/<name>/policy.pt [ARGS="--baseline tracking"]
eval: $(STAMP)
	@test -n "$(CHECKPOINT)" || { echo "error: give the policy to evaluate, e.g. make eval CHECKPOINT=runs/<name>/policy.pt" >&2; exit 2; }
	$(PY) -m agents.evaluate --checkpoint $(CHECKPOINT) $(ARGS)

# Retrain the policy bundled for `make demo` (agents/pretrained/ddqn-paper.pt) in two stages, about
# 35 min on 2 cores: DAgger from the yielding rule (agents/configs/imitate-paper.yaml), then
# Double-DQN with 2 Ray workers from that network (agents/configs/ddqn-paper-taught.yaml); bundle
# its best_policy.pt (best validation success) and evaluate it against tracking on 50 test seeds
pretrained: $(STAMP)
	rm -rf $(PRETRAINED_RUN)
	$(PY) -m agents.imitate --config agents/configs/imitate-paper.yaml --rounds 6 --floors 20 --out $(PRETRAINED_RUN)/imitate
	$(PY) -m agents.train --config agents/configs/ddqn-paper-taught.yaml --set init_policy=$(PRETRAINED_RUN)/imitate/best_policy.pt --out $(PRETRAINED_RUN)/train $(ARGS)
	$(PY) -c "import os, shutil; shutil.copyfile('$(PRETRAINED_RUN)/train/best_policy.pt', 'agents/pretrained/.ddqn-paper.pt.tmp'); os.replace('agents/pretrained/.ddqn-paper.pt.tmp', 'agents/pretrained/ddqn-paper.pt')"
	$(PY) -m agents.evaluate --checkpoint agents/pretrained/ddqn-paper.pt --robots 40 --episodes 50 --baseline tracking --out $(PRETRAINED_RUN)/evaluate-40.csv

# The bundled policy on the test seeds of issue 15, as the README's results give them: 50 episodes
# per fleet size on paper (4 to 160 robots, tracking under the shield beside it on the same seeds)
# and with random obstacles (20 to 160), and 5 on large at 1000 robots; per-robot rows into
# runs/pretrained-ddqn-paper/eval/, a table per setting on stdout (about an hour on 2 cores)
pretrained-eval: $(STAMP)
	for n in 4 8 20 40 80 160; do $(PY) -m agents.evaluate --checkpoint agents/pretrained/ddqn-paper.pt --robots $$n --episodes 50 --baseline tracking --out $(PRETRAINED_RUN)/eval/paper-$${n}r.csv || exit 1; done
	for n in 20 40 80 160; do $(PY) -m agents.evaluate --checkpoint agents/pretrained/ddqn-paper.pt --robots $$n --episodes 50 --obstacles random --out $(PRETRAINED_RUN)/eval/random-obstacles-$${n}r.csv || exit 1; done
	$(PY) -m agents.evaluate --checkpoint agents/pretrained/ddqn-paper.pt --layout large --robots 1000 --episodes 5 --out $(PRETRAINED_RUN)/eval/large-1000r.csv

# Retrain the policy bundled for the shield (agents/configs/ddqn-shield.yaml, training seeds 0, 1
# and 2, 13 to 20 min each), bundle the one agents.choose picks on spare validation shifts (never
# test seeds), then evaluate it against tracking and balanced tracking on 50 test shifts at 40
# robots and 10 at 160.
pretrained-shield: $(STAMP)
	rm -rf $(SHIELD_RUNS)
	for seed in 0 1 2; do $(PY) -m agents.train --config agents/configs/ddqn-shield.yaml --seed $$seed --out $(SHIELD_RUNS)/s$$seed $(ARGS) || exit 1; done
	$(PY) -m agents.choose --runs $(SHIELD_RUNS)/s0 $(SHIELD_RUNS)/s1 $(SHIELD_RUNS)/s2 --out agents/pretrained/ddqn-shield.pt --work $(SHIELD_RUNS)/choose --jobs $(JOBS)
	$(PY) -m agents.evaluate --checkpoint agents/pretrained/ddqn-shield.pt --robots 40 --episodes 50 --mode saturated --shift 1800 --baseline tracking tracking-balanced --out $(SHIELD_RUNS)/evaluate-40.csv
	$(PY) -m agents.evaluate --checkpoint agents/pretrained/ddqn-shield.pt --robots 160 --episodes 10 --mode saturated --shift 1800 --baseline tracking tracking-balanced --out $(SHIELD_RUNS)/evaluate-160.csv

# The bundled policies on 50 floors drawn from test seeds (networks/random_floor.py), 20 robots,
# beside tracking and the reservation planner on the same floors: writes reports/unseen/ (3 min)
unseen: $(STAMP)
	$(PY) -m agents.evaluate --checkpoint agents/pretrained/ddqn-paper.pt --floors random --robots 20 --episodes 50 --baseline tracking planner --out reports/unseen/ddqn-paper-20r.csv
	$(PY) -m agents.evaluate --checkpoint agents/pretrained/ddqn-shield.pt --floors random --robots 20 --episodes 50 --baseline tracking planner --out reports/unseen/ddqn-shield-20r.csv

# The paper's experiments (fig7-fig14, table3), resumable: make experiments [QUICK=1] [JOBS=2]
# Full size is about 2 hours on 2 cores; QUICK=1 runs every one small, in minutes, into reports/quick/.
QUICK ?=
JOBS  ?= 2
experiments: $(STAMP)
	$(PY) -m agents.experiments $(if $(QUICK),--quick) --jobs $(JOBS) $(ARGS)

# Tracking vs reservation planner vs Double-DQN, 4-160 robots, one task each, a demand-limited
# and a saturated lifelong shift: make compare [LAYOUT=paper] [QUICK=1] [CHECKPOINT=F] [JOBS=2]
# [ARGS="--robots 20 40"]; another floor than paper goes to reports/compare-<layout>/
compare: $(STAMP)
	$(PY) -m agents.compare $(if $(QUICK),--quick) --layout $(LAYOUT) --jobs $(JOBS) $(if $(CHECKPOINT),--checkpoint $(CHECKPOINT)) $(ARGS)
	$(PY) -m analysis.report --reports $(if $(QUICK),reports/quick,reports)

# Watch one episode in sumo-gui: make gui [LAYOUT=paper] [CONTROLLER=tracking|tracking-balanced|planner | CHECKPOINT=F]
# [ARGS="--robots 40"]; needs a display (or: xvfb-run -a make gui ARGS="--screenshot shot.png")
gui: $(STAMP)
	$(PY) -m agents.gui --layout $(LAYOUT) $(if $(CHECKPOINT),--checkpoint $(CHECKPOINT),$(if $(CONTROLLER),--controller $(CONTROLLER))) $(ARGS)

# Tracking under the shield's zone control at scale (paper 20-160, large 1000, random floors,
# lifelong): make shield [QUICK=1] [JOBS=2]; writes reports/shield/ (reports/quick/shield/)
shield: $(STAMP)
	$(PY) -m agents.shield $(if $(QUICK),--quick) --jobs $(JOBS) $(ARGS)

# Where a floor saturates under the shield: its busiest junctions and its stations' service
# rates, tracking on validation seeds: make bottlenecks [LAYOUT=paper] [ROBOTS=40] [ARGS="--lifelong"]
bottlenecks: $(STAMP)
	$(PY) -m agents.bottlenecks --layout $(LAYOUT) $(if $(filter command line environment,$(origin ROBOTS)),--robots $(ROBOTS)) $(ARGS)

# Rebuild figures, aggregated CSVs and summary.md from the CSVs on disk, without training
report: $(STAMP)
	$(PY) -m analysis.report --reports reports
	@if [ -d reports/quick ]; then $(PY) -m analysis.report --reports reports/quick; fi

# One episode as a GIF: make animate RUN=runs/<name> | CHECKPOINT=file.pt | CONTROLLER=tracking [ARGS="--robots 20"]
RUN ?=
CONTROLLER ?=
animate: $(STAMP)
	@test -n "$(RUN)$(CHECKPOINT)$(CONTROLLER)" || { echo "error: say what to animate, e.g. make animate RUN=runs/<name> or CONTROLLER=tracking" >&2; exit 2; }
	$(PY) -m agents.animate $(if $(RUN),--run $(RUN)) $(if $(CHECKPOINT),--checkpoint $(CHECKPOINT)) $(if $(CONTROLLER),--controller $(CONTROLLER)) $(ARGS)

# Leak check: 300 training episodes in one process (memory after warm-up) and a killed Ray run
soak: $(STAMP)
	$(PY) -m agents.soak $(ARGS)

# The virtual display (Xvfb, xwd) for the tests of sumo-gui and netedit, where apt-get can
# install it; without it those tests are skipped with the reason
test: $(STAMP)
	@command -v xvfb-run >/dev/null 2>&1 && command -v xwd >/dev/null 2>&1 || \
	  { command -v apt-get >/dev/null 2>&1 && { apt-get install -y -q xvfb x11-apps >/dev/null 2>&1 || \
	    { apt-get update -q >/dev/null 2>&1 && apt-get install -y -q xvfb x11-apps >/dev/null 2>&1; }; }; } || \
	  echo "note: could not install xvfb and x11-apps; the display tests will be skipped"
	$(PY) -m pytest -n 2 -q

net: $(STAMP)
	$(PY) -m networks.build --all

net-edit: $(STAMP)
	$(PY) -m networks.edit $(LAYOUT)

# Performance figures into reports/bench/bench.csv (a few minutes; QUICK=1: under a minute,
# into reports/quick/bench/bench.csv so the committed full results stay as they are)
bench: $(STAMP)
	$(PY) -m agents.bench $(if $(QUICK),--quick) $(ARGS)

clean:
	rm -rf networks/built reports/demo reports/eval reports/quick .pytest_cache
