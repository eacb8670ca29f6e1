"""The contact detector's shared table (test/data/contact_cases.yaml), run by every port."""

from __future__ import annotations

import pytest
from contact_ports import PORTS
from contact_table import START, STOP, Case, check_expected, load_cases

from octogripper_ros.task.contact import ContactConfig, ContactDetector, ContactRule

CASES = load_cases()


@pytest.mark.parametrize("port", sorted(PORTS))
@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_case(case: Case, port: str) -> None:
    out = PORTS[port](ContactConfig.from_dict(case.config, case.name), case.stream)
    check_expected(case, out)


# What a person reads in the logs says the rule that decided (task/contact.py only: the board
# sends the rule, the host writes the words).
PHRASE = {
    ContactRule.SETTLED: "settled (slope",
    ContactRule.LEARN_TIMEOUT: "NOT settled",
    ContactRule.DROP: "below the open level",
    ContactRule.PULL_DOWN: "sealed during pull-down",
    ContactRule.VACUUM_ON: "sealed at vacuum-on",
    ContactRule.BACK_OPEN: "back within",
    ContactRule.RISE: "risen",
}


def test_every_rule_is_in_the_table_and_its_evidence_says_so() -> None:
    seen: set[ContactRule] = set()
    for case in CASES:
        det = ContactDetector(ContactConfig.from_dict(case.config, case.name))
        s = case.stream
        for code, t_ms, kpa in zip(s.code.tolist(), s.t_ms.tolist(), s.kpa.tolist(), strict=True):
            if code == START:
                det.start(t_ms / 1000.0)
            elif code == STOP:
                det.stop()
            elif (ev := det.update(t_ms / 1000.0, kpa)) is not None:
                assert ev.rule is not None and PHRASE[ev.rule] in ev.evidence, (case.name, ev)
                assert ev.latency_s == pytest.approx(ev.t - ev.onset_t)
                seen.add(ev.rule)
    assert seen == set(ContactRule)
