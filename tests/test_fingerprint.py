"""``planefx.fingerprint``: the key :class:`planefx.Renderer` compares a project's parts by is
exactly as fine as their plain pickle: two values get the same fingerprint if and only if
they pickle to the same bytes (every field by value, types exact), whatever is edited."""
from __future__ import annotations

import copy
import pickle
from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st

from planefx.editor.project import load_project
from planefx.fingerprint import fingerprint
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


@settings(max_examples=150, deadline=None)
@given(st.data())
def test_an_edit_changes_the_fingerprint_exactly_when_it_changes_the_pickle(data):
    project = copy.deepcopy(PROJECT)
    before = copy.deepcopy(_parts(project))
    assert _same_both_ways(_parts(project), before)
    places = _targets(project)
    for _ in range(data.draw(st.integers(1, 3))):
        owner, key = data.draw(st.sampled_from(places))
        value = data.draw(VALUES)
        if isinstance(owner, dict):
            dict.__setitem__(owner, key, value)
        else:
            object.__setattr__(owner, key, value)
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
