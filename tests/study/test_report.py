"""The demo report's numbers say what they are: per-case lists with their cases, ratios in
words, the quick run's note."""

from __future__ import annotations

from wiperrs.study import demo, report, stability


def test_a_per_case_list_names_its_cases() -> None:
    text = report._fmt_numbers("heel_pressure_N_per_m_by_attachment", [13.19, 15.38, 17.61])
    assert text == "13.19 at 0.46 L, 15.38 at 0.5 L, 17.61 at 0.54 L"
    assert report._fmt_numbers("x_by_curvature", [1.0, 2.0, 3.0]).endswith("at 0.2 1/m")
    assert report._fmt_numbers("other", [1.0, 2.0]) == "[1, 2]"


def test_a_huge_ratio_reads_as_an_order_of_magnitude() -> None:
    assert stability._times(3.21) == "3.21 times larger"
    assert stability._times(5.05e9) == "about 10^9 times larger (nil at the tip)"


def test_the_quick_note_names_what_the_quick_run_shortened() -> None:
    note = demo.quick_note()[0]
    assert f"{demo.QUICK_SECONDS:g} s instead of {demo.FULL_SECONDS:g} s" in note
    assert f"{stability.QUICK_WIPE_ANGLES} wipe angles" in note


def test_a_text_off_the_canvas_is_found_and_ticks_beyond_the_view_are_not() -> None:
    import matplotlib.pyplot as plt

    from wiperrs._common.style import figure, texts_outside

    fig, ax = figure()
    ax.plot([0.0, 1.0], [0.0, 1.0])
    assert texts_outside(fig) == []
    ax.text(1.2, 0.5, "beyond the right edge", transform=ax.transAxes)
    fig.suptitle("x" * 400)
    assert sorted(texts_outside(fig)) == ["beyond the right edge", "x" * 400]
    plt.close(fig)
