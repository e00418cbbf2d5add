import pytest

from mppi_torch.labels import method_label, qualifier, with_qualifiers, without_qualifier


@pytest.mark.parametrize("others", [[], ["matched"], ["matched", "weighting=softmax"]])
def test_a_qualifier_written_by_method_label_is_taken_off_by_without_qualifier(others):
    with_it = method_label("Normal", others + [qualifier("noise_correlation", 6.5)])
    assert without_qualifier(with_it, "noise_correlation") == method_label("Normal", others)
    assert without_qualifier(with_it + " [dt 0.005]", "noise_correlation") == method_label("Normal", others) + " [dt 0.005]"


def test_labels_without_the_qualifier_come_back_unchanged():
    for label in ["CubicSpline-k4", "Bezier-cp4 (matched)", "Normal (noise_correlation_x=2)", "LinearInterp-w10 [a (b)]"]:
        assert without_qualifier(label, "noise_correlation") == label


def test_qualifier_prints_numbers_without_trailing_zeros():
    assert qualifier("noise_correlation", 13.0) == "noise_correlation=13"
    assert method_label("CubicSpline-k4", [qualifier("noise_correlation", 3.25)]) == "CubicSpline-k4 (noise_correlation=3.25)"


def test_with_qualifiers_adds_to_the_qualifiers_a_label_has():
    assert with_qualifiers("Bezier-cp4", ["nominal_mode=knots"]) == "Bezier-cp4 (nominal_mode=knots)"
    assert with_qualifiers("Normal (matched)", ["nominal_mode=knots"]) == "Normal (matched, nominal_mode=knots)"
    assert with_qualifiers("Normal (matched) [dt 0.005]", ["a=1", "b=2"]) == "Normal (matched, a=1, b=2) [dt 0.005]"
    assert with_qualifiers("CubicSpline-k4", []) == "CubicSpline-k4"
