"""Object tracks: association across views, nudges, pooled classes, and the attempt bound."""

from dataclasses import replace

import numpy as np
import pytest

from executive.recovery import RecoveryMachine
from executive.skills.perception import Detection
from executive.skills.tracking import LOST_AFTER_VIEWS, TrackBook

CLASSES = ("tool", "tube", "box", "3d_print", "scrap")


def seen(x: float, y: float, length: float = 0.2, label: str = "tool",
         sure: float = 0.9) -> Detection:
    """A detection of a bar ``length`` long along x, centred at (x, y), labelled ``label``."""
    xs = np.linspace(x - length / 2, x + length / 2, 40)
    points = np.stack([xs, np.full_like(xs, y), np.full_like(xs, 0.01)], axis=1)
    points = np.concatenate([points, points + [0.0, 0.01, 0.0]])
    posterior = np.full(len(CLASSES), (1 - sure) / (len(CLASSES) - 1))
    posterior[CLASSES.index(label)] = sure
    return Detection(np.zeros((4, 4), bool), points, points.mean(axis=0), 0.02, (0, 0, 1, 1),
                     label, sure, tuple(posterior))


def test_an_object_seen_again_in_place_keeps_its_track():
    book = TrackBook(CLASSES)
    first = book.observe([seen(1.0, 0.0), seen(1.3, 0.3, 0.05, "box")])
    again = book.observe([seen(1.302, 0.301, 0.05, "box"), seen(1.004, -0.003)])
    assert {d.track for d in first} == {d.track for d in again} == {1, 2}
    assert again[0].track == first[1].track


def test_a_nudged_object_keeps_its_track_once_disturbed():
    book = TrackBook(CLASSES)
    (wrench,) = book.observe([seen(1.0, 0.0)])
    book.disturb(wrench.track)
    (moved,) = book.observe([seen(1.0, 0.09)])
    assert moved.track == wrench.track


def test_an_object_dropped_on_the_way_is_found_where_it_fell_with_its_attempts():
    book = TrackBook(CLASSES)
    (wrench,) = book.observe([seen(1.0, 0.0)])
    book.get(wrench.track).filter.predict(0.0)
    book.dropped(wrench.track, np.array([0.8, -0.7]))
    (fallen, other) = book.observe([seen(0.86, -0.64), seen(1.0, 0.0, 0.05, "box")])
    assert fallen.track == wrench.track
    assert other.track != wrench.track  # the place it was picked from holds another object
    assert np.allclose(book.get(wrench.track).position[:2], [0.86, -0.64], atol=0.01)


def test_a_fallen_object_seen_cut_by_the_workspace_edge_keeps_its_track_and_length():
    # The drill-bit case fell across the workspace's near edge: the survey saw 6 of its 13 cm.
    book = TrackBook(CLASSES)
    (case,) = book.observe([seen(1.0, 0.0, 0.13, "box")])
    length = book.get(case.track).length_m
    book.dropped(case.track, np.array([0.42, -0.2]))
    sliver = replace(seen(0.41, -0.18, 0.06, "box"), clipped=True)
    (fallen,) = book.observe([sliver])
    assert fallen.track == case.track
    assert book.get(case.track).length_m == length
    assert book.observe([seen(0.39, -0.19, 0.13, "box")])[0].track == case.track


def test_an_object_first_seen_clipped_is_matched_when_seen_whole():
    book = TrackBook(CLASSES)
    (part,) = book.observe([replace(seen(1.0, 0.0, 0.05, "box"), clipped=True)])
    (whole,) = book.observe([seen(1.0, 0.005, 0.13, "box")])
    assert whole.track == part.track
    assert not book.get(part.track).length_clipped


def test_an_undisturbed_object_far_from_its_track_is_another_object():
    book = TrackBook(CLASSES)
    (a,) = book.observe([seen(1.0, 0.0)])
    (b,) = book.observe([seen(1.0, 0.09)])
    assert a.track != b.track


def test_objects_of_very_different_size_never_swap_tracks():
    book = TrackBook(CLASSES)
    (long_one,) = book.observe([seen(1.0, 0.0, 0.3)])
    book.disturb(long_one.track)
    (short_one,) = book.observe([seen(1.0, 0.02, 0.04)])
    assert short_one.track != long_one.track


def test_a_track_unseen_where_the_camera_looked_is_lost_after_its_views():
    book = TrackBook(CLASSES)
    (d,) = book.observe([seen(1.0, 0.0)])
    for _ in range(LOST_AFTER_VIEWS - 1):
        book.observe([])
    assert book.get(d.track).state == "active"
    book.observe([])
    assert book.get(d.track).state == "lost"


def test_a_track_out_of_view_is_not_counted_unseen():
    book = TrackBook(CLASSES)
    (d,) = book.observe([seen(1.0, 0.0)])
    for _ in range(3 * LOST_AFTER_VIEWS):
        book.observe([], in_view=lambda p: False)
    assert book.get(d.track).state == "active"


def test_a_confident_view_outweighs_an_unsure_one_in_the_pooled_class():
    book = TrackBook(CLASSES)
    (d,) = book.observe([seen(1.0, 0.0, label="scrap", sure=0.35)])
    fused = book.relabel(d.track, seen(1.0, 0.0, label="box", sure=0.95))
    assert fused.label == "box" and fused.track == d.track


def test_an_object_given_up_on_is_recognised_not_started_over():
    book = TrackBook(CLASSES)
    (d,) = book.observe([seen(1.0, 0.0)])
    book.end(d.track, "given_up")
    (again,) = book.observe([seen(1.01, 0.0)])
    assert again.track == d.track


def test_a_nudged_object_keeps_its_attempts_and_cannot_escape_the_bound():
    book, machine = TrackBook(CLASSES), RecoveryMachine(max_attempts_per_object=4)
    (wrench,) = book.observe([seen(1.0, 0.0)])
    y = 0.0
    for attempt in range(1, 4):
        machine.chose(wrench)
        assert machine.ledger.attempt == attempt
        machine.decide("grasp.miss", machine.ledger.attempt)
        machine.apply("replan_excluding")
        book.disturb(wrench.track)
        y += 0.09  # each miss pushes it 9 cm: farther than SAME_OBJECT_M
        (wrench,) = book.observe([seen(1.0, y)])
    machine.chose(wrench)
    assert machine.ledger.attempt == 4
    assert machine.decide("grasp.miss", machine.ledger.attempt).action == "skip_object"


def test_an_object_left_for_another_takes_up_its_attempts_when_chosen_again():
    book, machine = TrackBook(CLASSES), RecoveryMachine()
    a, b = book.observe([seen(1.0, 0.0), seen(1.4, 0.4, 0.05, "box")])
    machine.chose(a)
    machine.apply("replan_excluding", failed_grasp="grasp on a")
    machine.chose(b)
    assert (machine.ledger.attempt, machine.ledger.excluded) == (1, [])
    index_b = machine.ledger.object
    machine.chose(a)
    assert (machine.ledger.attempt, machine.ledger.excluded) == (2, ["grasp on a"])
    assert machine.ledger.object != index_b


def test_a_pooled_class_with_a_close_runner_up_is_ambiguous_and_a_clear_one_is_not():
    from executive.skills.stages.align import ambiguous
    assert ambiguous(np.array([0.45, 0.40, 0.05, 0.05, 0.05]))
    assert not ambiguous(np.array([0.69, 0.31, 0.0, 0.0, 0.0]))
    assert not ambiguous(None)


def test_a_detection_near_an_object_given_up_on_is_that_object_even_unassociated():
    book = TrackBook(CLASSES)
    (d,) = book.observe([seen(1.0, 0.0)])
    book.end(d.track, "given_up")
    assert book.near_given_up(np.array([1.06, 0.03, 0.0]))
    assert not book.near_given_up(np.array([1.3, 0.0, 0.0]))


def test_an_object_given_up_after_a_push_does_not_take_its_neighbour_for_itself():
    book = TrackBook(CLASSES)
    stuck, neighbour = book.observe([seen(1.0, 0.0, 0.05), seen(1.0, 0.15, 0.05)])
    book.disturb(stuck.track)
    book.end(stuck.track, "given_up")
    (only,) = book.observe([seen(1.0, 0.15, 0.05)])
    assert only.track == neighbour.track
    assert book.get(stuck.track).position[1] == pytest.approx(0.005, abs=1e-3)  # where it was
