"""Figures 3.5-3.9."""




from biped_pin.planners import (
    Gait,
    step_references,
)


def test_chapter_3_figures_are_written(plan, tmp_path):
    from biped_pin.plots.chapter3 import chapter_3_figures

    paths = chapter_3_figures(plan, step_references(Gait(), plan), tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig_3_5.png", "fig_3_6.png", "fig_3_7.png", "fig_3_9.png"]
    for p in paths:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 10_000
