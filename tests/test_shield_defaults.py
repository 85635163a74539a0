"""The shield's rules by default (sumo_env.env.SHIELD_DEFAULTS): under safety="shield" a rule
not given is on (least slack first, station lanes, exit first, room by lane), without the shield it is off,
and a policy saved before the rules were the shield's defaults keeps running without them."""
import pytest

import sumo_env
from agents.training import checkpoint
from agents.training.config import ConfigError, make_config, make_env
from agents.training.evaluation import rule_controller
from sumo_env.env import SHIELD_DEFAULTS, SHIELD_OFF

BUNDLED_SHIELD = "agents/pretrained/ddqn-shield.pt"   # trained under the shield's default rules


def rules(env) -> dict:
    return {key: getattr(env, key) for key in SHIELD_DEFAULTS}


def test_the_environment_under_the_shield_keeps_its_rules_unless_told_otherwise():
    assert SHIELD_DEFAULTS == {"zone_order": "slack", "station_lanes": True, "exit_first": True,
                               "station_entry": False, "lane_room": True, "keep_off_stations": False,
                               "arrive_by_entry": False}
    for safety, expected in (("shield", SHIELD_DEFAULTS), ("none", SHIELD_OFF), ("sumo", SHIELD_OFF)):
        env = sumo_env.parallel_env(layout="tiny", num_robots=2, safety=safety)
        assert rules(env) == expected
        env.close()
    env = sumo_env.parallel_env(layout="tiny", num_robots=2, safety="shield", zone_order="arrival",
                                station_lanes=False, exit_first=False, lane_room=False)
    assert rules(env) == SHIELD_OFF
    env.close()
    with pytest.raises(sumo_env.ConfigError, match="rule of the shield"):
        sumo_env.parallel_env(layout="tiny", num_robots=2, safety="none", exit_first=True)
    with pytest.raises(sumo_env.ConfigError, match="rule of the shield"):
        sumo_env.parallel_env(layout="tiny", num_robots=2, safety="none", keep_off_stations=True)
    with pytest.raises(sumo_env.ConfigError, match="rule of the shield"):
        sumo_env.parallel_env(layout="tiny", num_robots=2, safety="none", arrive_by_entry=True)


def test_a_config_holds_the_rules_it_trains_with():
    assert {k: getattr(make_config({"safety": "shield"}), k) for k in SHIELD_DEFAULTS} == SHIELD_DEFAULTS
    assert {k: getattr(make_config({}), k) for k in SHIELD_DEFAULTS} == SHIELD_OFF
    cfg = make_config({"safety": "shield"}, {"station_lanes": "false", "zone_order": "arrival"})
    assert (cfg.zone_order, cfg.station_lanes, cfg.exit_first) == ("arrival", False, True)
    assert make_config(cfg.to_dict()) == cfg   # what a run saves reads back the same
    with pytest.raises(ConfigError, match="use safety=shield or station_lanes=false"):
        make_config({}, {"station_lanes": "true"})


def test_the_bundled_shield_policy_runs_under_the_rules_it_was_trained_with():
    payload = checkpoint.load(BUNDLED_SHIELD)
    assert payload["config"]["safety"] == "shield"
    assert {k: payload["config"][k] for k in SHIELD_DEFAULTS} == SHIELD_DEFAULTS


def test_a_policy_saved_before_the_rules_runs_without_them_and_so_does_tracking_beside_it(tmp_path):
    payload = checkpoint.load(BUNDLED_SHIELD)
    # the same weights as a file saved before the rules existed: its config names none of them
    old = {k: v for k, v in payload["config"].items() if k not in SHIELD_DEFAULTS}
    checkpoint.save(tmp_path / "old.pt", cfg=old, obs_size=payload["obs_size"], learner_state=payload["learner"],
                    progress=payload["progress"], policy_only=True)
    payload = checkpoint.load(tmp_path / "old.pt")
    cfg = make_config(payload["config"], {"layout": "tiny", "robots": 2})
    assert {k: getattr(cfg, k) for k in SHIELD_DEFAULTS} == SHIELD_OFF
    _, env = rule_controller("tracking", cfg)
    assert rules(env) == SHIELD_OFF   # the same shield as the policy it is compared with
    env.close()


def test_tracking_beside_a_policy_trained_without_the_shield_gets_the_shields_rules():
    cfg = make_config({"layout": "tiny", "robots": 2})
    for name, expected in (("tracking", SHIELD_DEFAULTS), ("tracking-balanced", SHIELD_DEFAULTS),
                           ("planner", SHIELD_OFF)):
        _, env = rule_controller(name, cfg)
        assert rules(env) == expected, name
        env.close()
    env = make_env(make_config({"layout": "tiny", "robots": 2, "safety": "shield"}), safety="none")
    assert rules(env) == SHIELD_OFF
    env.close()
