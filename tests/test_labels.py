import pytest

from mppi_torch.labels import method_label, method_name, qualifier, with_qualifiers, without_qualifier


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


def test_with_qualifiers_does_not_repeat_a_qualifier():
    assert with_qualifiers("Normal (matched, a=1)", ["a=1", "b=2"]) == "Normal (matched, a=1, b=2)"
    assert with_qualifiers("Normal", ["a=1", "a=1"]) == "Normal (a=1)"


@pytest.mark.parametrize("label", ["Bezier-cp4", "Bezier-cp4 (matched)", "Bezier-cp4 (matched, a=1) [x=[0.1, 0.2]]",
                                   "Bezier-cp4 [task.noise_sigma.walk=[0.12,0.2,0.2]]"])
def test_method_name_drops_qualifiers_and_variants(label):
    assert method_name(label) == "Bezier-cp4"
