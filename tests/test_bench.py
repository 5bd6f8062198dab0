"""`icepd bench`'s contact-heavy case: what it reports is consistent (the share of step time in
contact, and the machine-comparable seconds per particle and step, come from the same timings)."""
from icepd.bench import contact_bench


def test_contact_bench_reports_consistent_figures():
    r = contact_bench(1, quick=True)
    assert r["case"] == "impact_90mps" and r["threads"] == 1 and r["steps"] == 150
    assert 0.0 < r["contact_share"] < 1.0
    contact = r["contact_ns_per_particle_step"] * 1e-9 * r["particles"] * r["steps"]
    wall = r["bonds"] * r["steps"] / r["bond_updates_per_second"]
    assert abs(contact / wall - r["contact_share"]) < 1e-9 * r["contact_share"]
