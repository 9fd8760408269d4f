"""``planefx.fingerprint``: the key :class:`planefx.Renderer` compares a project's parts by is
exactly as fine as their plain pickle: two values get the same fingerprint if and only if
they pickle to the same bytes (every field by value, types exact), whatever is edited; a
:class:`Watch` of them holds only while they pickle as they did."""
from __future__ import annotations

import copy
import pickle
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planefx.editor.project import load_project
from planefx.fingerprint import Watch, fingerprint, watch
from planefx.passes.settings import Field, PassSettings

ROOT = Path(__file__).resolve().parents[1]
PROJECT = load_project(ROOT / "projects" / "showcase.json")


def _parts(project):
    """What the renderer fingerprints: every field but the camera, and the path."""
    return [v for k, v in vars(project).items() if k != "camera"], project.path


def _same_both_ways(a, b) -> bool:
    by_pickle = pickle.dumps(a, protocol=pickle.HIGHEST_PROTOCOL) == pickle.dumps(
        b, protocol=pickle.HIGHEST_PROTOCOL)
    assert (fingerprint(a) == fingerprint(b)) == by_pickle
    return by_pickle


def _targets(project):
    """(object, attribute or key) places of the project a test may set."""
    places = [(project, "ambient"), (project, "background"), (project, "light_model")]
    for light in project.lights:
        places += [(light, k) for k in vars(light)]
    for obj in project.objects:
        places += [(obj, k) for k in vars(obj) if k not in ("mesh", "transform", "material")]
        places += [(obj.transform, k) for k in vars(obj.transform)]
        places += [(obj.material, k) for k in vars(obj.material)]
        places += [(obj.mesh.params, k) for k in obj.mesh.params]
    for s in (project.passes.transparent, project.passes.reflection, project.passes.shadow):
        places += [(s, k) for k in s]
    return places


VALUES = st.one_of(st.floats(allow_nan=False), st.integers(-3, 3), st.booleans(), st.none(),
                   st.text(max_size=3), st.tuples(st.floats(-2, 2), st.floats(-2, 2)),
                   st.lists(st.integers(0, 2), max_size=3))


def _edit(data, project) -> None:
    """One to three values drawn set at places of ``project`` drawn (:func:`_targets`)."""
    places = _targets(project)
    for _ in range(data.draw(st.integers(1, 3))):
        owner, key = data.draw(st.sampled_from(places))
        value = data.draw(VALUES)
        if isinstance(owner, dict):
            dict.__setitem__(owner, key, value)
        else:
            object.__setattr__(owner, key, value)


@settings(max_examples=150, deadline=None)
@given(st.data())
def test_an_edit_changes_the_fingerprint_exactly_when_it_changes_the_pickle(data):
    project = copy.deepcopy(PROJECT)
    before = copy.deepcopy(_parts(project))
    assert _same_both_ways(_parts(project), before)
    _edit(data, project)
    _same_both_ways(_parts(project), before)


def test_equal_values_of_other_types_differ():
    keys = []
    for field, value in (("ambient", 1.0), ("ambient", 1), ("ambient", True),
                         ("background", (0.5, 0.5, 0.5)), ("background", [0.5, 0.5, 0.5])):
        edited = copy.deepcopy(PROJECT)
        setattr(edited, field, value)
        keys.append(fingerprint(_parts(edited)))
    assert len(set(keys)) == len(keys)


def test_a_settings_class_made_after_the_first_fingerprint_is_fingerprinted_by_value():
    fingerprint(_parts(PROJECT))  # the known classes are worked out now

    class Late(PassSettings):
        width: float = Field(1.0, ge=0.0, help="a width")

    Late.__qualname__ = "Late"  # found by name, as a plugin's module-level class is
    globals()["Late"] = Late
    a, b = copy.deepcopy(PROJECT), copy.deepcopy(PROJECT)
    a.passes.plugins["late"], b.passes.plugins["late"] = Late(width=2.0), Late(width=2.0)
    assert _same_both_ways(_parts(a), _parts(b))
    b.passes.plugins["late"]["width"] = 3.0
    assert not _same_both_ways(_parts(a), _parts(b))


def test_an_attribute_added_to_a_model_object_is_seen():
    a, b = copy.deepcopy(PROJECT), copy.deepcopy(PROJECT)
    b.objects[0].extra = 1.0
    assert not _same_both_ways(_parts(a), _parts(b))


# -- Watch: the same parts, by identity, or not held


def _rest(project) -> tuple:
    """What the renderer watches: every field but the camera (a new tuple each call)."""
    return tuple(v for k, v in vars(project).items() if k != "camera")


def test_a_watch_holds_an_untouched_value_and_a_new_tuple_of_the_same_parts():
    project = copy.deepcopy(PROJECT)
    w = Watch.of(_rest(project))
    assert w is not None and w.holds(_rest(project)) and w.holds(list(_rest(project)))
    assert w.holds(_rest(replace(project, camera=replace(project.camera, eye=(1.0, 2.0, 3.0)))))
    assert not w.holds(_rest(copy.deepcopy(project)))  # equal, but other objects


@settings(max_examples=150, deadline=None)
@given(st.data())
def test_a_watch_that_holds_after_edits_means_the_pickle_is_as_it_was(data):
    project = copy.deepcopy(PROJECT)
    before = pickle.dumps(_rest(project), protocol=pickle.HIGHEST_PROTOCOL)
    w = Watch.of(_rest(project))
    _edit(data, project)
    holds = w.holds(_rest(project))
    if holds:
        assert pickle.dumps(_rest(project), protocol=pickle.HIGHEST_PROTOCOL) == before


def _edited(edit):
    project = copy.deepcopy(PROJECT)
    w = Watch.of(_rest(project))
    edit(project)
    return w.holds(_rest(project))


def _rename_last(d):
    d["renamed"] = d.pop(list(d)[-1])  # the values in the same order, one key another


def _swap_keys(d):
    items = list(d.items())
    d.clear()
    d.update(reversed(items))


EDITS = {
    "an object appended": lambda p: p.objects.append(copy.deepcopy(p.objects[0])),
    "the objects reordered": lambda p: p.objects.reverse(),
    "a light removed": lambda p: p.lights.pop(),
    "an equal number of another type": lambda p: setattr(p.objects[0].material, "alpha",
                                                         int(p.objects[0].material.alpha)),
    "an equal new tuple": lambda p: setattr(p.objects[0].transform, "scale",
                                            tuple(map(float, p.objects[0].transform.scale))),
    "a vector made a list, then an item changed": lambda p: (
        setattr(p.objects[0].transform, "scale", list(p.objects[0].transform.scale)),
        p.objects[0].transform.scale.__setitem__(0, 2.0)),
    "a mesh parameter": lambda p: p.objects[0].mesh.params.__setitem__(
        next(iter(p.objects[0].mesh.params)), 0.25),
    "a settings value": lambda p: p.passes.shadow.__setitem__("alpha", 0.25),
    "a nested settings value": lambda p: setattr(p.passes.shadow.stitching_offset, "units",
                                                 -3.0),
    "a settings group's keys reordered": lambda p: _swap_keys(p.passes.shadow),
    "an attribute renamed, its value kept": lambda p: _rename_last(vars(p.objects[0])),
    "a mesh parameter renamed, its value kept": lambda p: _rename_last(p.objects[0].mesh.params),
    "an attribute added": lambda p: setattr(p.objects[0], "extra", 1.0),
    "an attribute deleted": lambda p: delattr(p.objects[0], "casts_shadow"),
    "a __dict__ replaced by an equal copy, then edited": lambda p: (
        setattr(p.objects[0], "__dict__", dict(vars(p.objects[0]))),
        setattr(p.objects[0], "name", "renamed")),
    "a class changed": lambda p: setattr(p.objects[0].transform, "__class__",
                                         type("Other", (type(p.objects[0].transform),), {})),
    "a settings group's class changed": lambda p: object.__setattr__(
        p.passes.shadow, "__class__", type("Other", (type(p.passes.shadow),), {})),
    "a plugin's settings added": lambda p: p.passes.plugins.__setitem__("x", {"enabled": True}),
}


@pytest.mark.parametrize("edit", list(EDITS))
def test_a_watch_sees_every_edit_in_place(edit):
    assert _edited(lambda p: None)  # no edit: held
    assert not _edited(EDITS[edit])


def test_a_value_freed_and_replaced_is_not_taken_for_the_old_one():
    """The watch keeps what it saw alive: a new object cannot take a freed one's identity."""
    project = copy.deepcopy(PROJECT)
    w = Watch.of(_rest(project))
    for _ in range(50):
        project.objects[0].transform.translation = tuple(
            float(x) + 1.0 for x in project.objects[0].transform.translation)
        assert not w.holds(_rest(project))


def test_parts_a_watch_cannot_tell_unchanged_make_none():
    project = copy.deepcopy(PROJECT)
    project.objects[0].material.color = np.array(project.objects[0].material.color)
    assert Watch.of(_rest(project)) is None
    assert Watch.of([{1, 2}]) is None and Watch.of([bytearray(b"x")]) is None


def test_watch_compares_by_pickle_then_by_identity_once_a_value_held():
    project = copy.deepcopy(PROJECT)
    first = watch(_rest(project))
    assert not isinstance(first, Watch) and first.holds(_rest(copy.deepcopy(project)))
    project.ambient = 0.5
    assert not first.holds(_rest(project))
    again = watch(_rest(project), first)  # the fingerprint first.holds made, not made again
    rest = _rest(project)
    assert again.holds(rest) and again.holds(_rest(copy.deepcopy(project)))
    held = again.held(rest)
    assert isinstance(held, Watch) and held.holds(_rest(project))
    assert watch(_rest(project), held).holds(_rest(copy.deepcopy(project)))
    project.ambient = 0.25
    assert not held.holds(_rest(project))
