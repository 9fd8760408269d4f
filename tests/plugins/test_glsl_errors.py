"""GLSL compile errors name the .glsl file and its own line numbers (passes/glsl.py): for a
plugin's two-stage file, its full-screen fragment file, with or without a #version line, and
for sources built from several files (the depth-peel program)."""
from __future__ import annotations

import re
import textwrap

import pytest

from planefx.passes.discovery import discover
from planefx.passes.glsl import GlslError, GlslSource, glsl_file, load_program
from planefx.passes.lit import LIT_SOURCE
from plugscenes import BOX, FLOOR, frame

PLUGIN = '''
from planefx.passes.plugin import PluginPass

class Broken(PluginPass):
    name = "broken"

    def setup(self, rc):
        self.program = self.{loader}(rc.ctx, "broken.glsl")

    def draw(self, rc, frame, view):
        raise AssertionError("never drawn")
'''

TWO_STAGES = """// a comment
#if defined VERTEX_SHADER
in vec3 in_position;
void main() { gl_Position = vec4(in_position, 1.0); }
#elif defined FRAGMENT_SHADER
out vec4 f_color;
void main() {
    f_color = vec4(nope, 1.0);
}
#endif
"""
FRAGMENT_ONLY = """out vec4 f_color;

void main() {
    f_color = vec4(1.0, missing, 0.0, 1.0);
}
"""


def _disabled_reason(tmp_path, make_renderer, loader, glsl):
    (tmp_path / "broken.py").write_text(PLUGIN.format(loader=loader))
    (tmp_path / "broken.glsl").write_text(glsl)
    reg = discover([tmp_path], entry_points=False)
    fr = frame([FLOOR, BOX], plugins={"broken": {"enabled": True}})
    passes, _ = reg.instantiate(fr.passes.plugins)
    _, stats = make_renderer(extra_passes=passes).render(fr)
    return {p.name: p.reason for p in stats.passes}["broken"]


@pytest.mark.parametrize("version", ["", "#version 330 core\n", "#version 450 core\n",
                                     "#version 150\n"])
def test_a_plugin_program_error_is_at_its_glsl_line(tmp_path, make_renderer, version):
    reason = _disabled_reason(tmp_path, make_renderer, "load_program",
                              version + TWO_STAGES)
    line = 8 + bool(version)  # `f_color = vec4(nope, 1.0);`
    glsl = re.escape(str(tmp_path / "broken.glsl"))
    assert re.search(rf"setup failed: raised GlslError: {glsl}:{line}:\d+: error: .*nope"
                     rf".* \(fragment stage\) \(at .*broken\.py:8\)$", reason), reason


@pytest.mark.parametrize("version", ["", "#version 330 core\n"])
def test_a_full_screen_fragment_error_is_at_its_glsl_line(tmp_path, make_renderer, version):
    reason = _disabled_reason(tmp_path, make_renderer, "load_fullscreen",
                              version + FRAGMENT_ONLY)
    line = 4 + bool(version)
    assert f"GlslError: {tmp_path / 'broken.glsl'}:{line}:" in reason, reason
    assert "missing" in reason and "(fragment stage)" in reason


def test_a_concatenated_source_maps_each_line_to_its_file(tmp_path, gl_ctx):
    """The depth peel's construction: a define, lit.glsl, then a file of its own."""
    extra = tmp_path / "extra.glsl"
    extra.write_text(textwrap.dedent("""\
        // appended after lit.glsl
        #if defined FRAGMENT_SHADER
        float unused() { return undefined_thing; }
        #endif
        """))
    source = "#define main lit_main\n" + LIT_SOURCE + glsl_file(extra)
    assert isinstance(source, GlslSource) and source.files[1:] == [str(LIT_SOURCE.files[0]),
                                                                   str(extra)]
    with pytest.raises(GlslError, match=rf"(?m)^{re.escape(str(extra))}:3:\d+: .*undefined_thing"
                                        rf".*\(fragment stage\)$"):
        load_program(gl_ctx, source, fragment_defines=("LIGHT_COUNT 1",))


def test_origins_survive_joins_mid_line():
    a = GlslSource("x\ny", name="a.glsl")
    joined = a + "z\nw" + GlslSource("\nq", name="b.glsl")
    assert str(joined) == "x\nyz\nw\nq"
    assert joined.origins == (("a.glsl", 1), ("a.glsl", 2), ("<string>", 2), ("b.glsl", 2))


def test_a_link_error_names_the_files(tmp_path, gl_ctx):
    path = tmp_path / "link.glsl"
    path.write_text("#if defined VERTEX_SHADER\nout float x;\n"
                    "void main() { gl_Position = vec4(0.0); x = 1.0; }\n"
                    "#else\nflat in int x; out vec4 c;\nvoid main() { c = vec4(x); }\n#endif\n")
    with pytest.raises(GlslError, match=rf"^{re.escape(str(path))}: link error: .*`x'"):
        load_program(gl_ctx, glsl_file(path))
