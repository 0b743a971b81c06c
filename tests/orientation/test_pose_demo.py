"""The demo section of full poses runs and reports the measured figures."""

from t2fmp_sklearn.demo import SECTIONS, DemoContext


def test_orientation_section_reports_errors_and_met_via_poses(tmp_path):
    (orientation_section,) = [
        s for s in SECTIONS if s.__name__ == "orientation_section"
    ]
    context = DemoContext(output_dir=tmp_path)
    title, table, notes = orientation_section(context)
    assert "poses" in title
    held_out, via = "held-out orientation error (°)", "via-pose angle (°)"
    assert table.loc["T2FMP, two via-poses", via] < 1e-6
    assert (table["max |‖q‖-1|"] < 1e-9).all()
    assert table.loc["T2FMP", held_out] < 2.0
    # Each measure in its own column: a via-pose gap is no held-out error.
    assert table[held_out].notna().tolist() == [True, True, False]
    assert table[via].notna().tolist() == [False, False, True]
    assert "error ratio" in notes
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        return
    assert (tmp_path / "orientation_frames.png").stat().st_size > 0
