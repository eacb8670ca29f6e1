"""The pressure/phase chart is written as a real PNG."""

from pathlib import Path

from octogripper_ros.timeline import PhaseSpan, plot_timeline


def test_timeline_png_is_written(tmp_path: Path) -> None:
    samples = {"inflation": [(0.0, 0.0), (1.0, 250.0)], "vacuum": [(0.0, 0.0), (1.0, -80.0)]}
    spans = [PhaseSpan("attach", 0.0, 0.5), PhaseSpan("wrap", 0.5, 1.0)]
    out = plot_timeline(samples, spans, tmp_path / "sub" / "t.png", title="test")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert out.stat().st_size > 5000
