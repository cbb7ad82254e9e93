"""Every option of every command says what it is, in which unit, and what its default is."""

import argparse
import re

from clayflow.cli.main import build_parser

#: a unit, or a word that says the number has none
UNIT = re.compile(r"(um|nN|us|kPa|deg|fJ|pg|\bK\b|mV|\bJ\b|fraction|ratio|factor|coefficient|"
                  r"relative|\bx\b|of max|mu_p|mu_s|\|)")


def _options(parser, path=()):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _options(sub, (*path, name))
        elif not isinstance(action, argparse._HelpAction):
            yield " ".join(path), parser, action


def test_every_option_has_a_help_text():
    missing = sorted({f"{cmd}: {'/'.join(a.option_strings) or a.dest}"
                      for cmd, _, a in _options(build_parser()) if not (a.help or "").strip()})
    assert not missing, "options without help: " + "; ".join(missing)


def test_every_number_option_names_its_unit():
    bare = sorted({f"{cmd}: {a.option_strings[0]}" for cmd, _, a in _options(build_parser())
                   if a.type is float and not UNIT.search(a.help or "")})
    assert not bare, "number options without a unit: " + "; ".join(bare)


def test_every_help_shows_the_default():
    hidden = []
    for cmd, parser, action in _options(build_parser()):
        if action.option_strings and action.default not in (None, False, argparse.SUPPRESS):
            shown = parser._get_formatter()._get_help_string(action)
            if "default" not in shown.lower():
                hidden.append(f"{cmd} {action.option_strings[0]}")
    assert not hidden, "defaults not shown: " + "; ".join(sorted(set(hidden)))
    approach = build_parser()._subparsers._group_actions[0].choices["approach"]
    assert "(default 0.025)" in approach.format_help()  # the rendered page carries them


def test_the_calibration_options_default_to_the_campaigns_own_defaults():
    """The CLI reads the campaign functions' defaults instead of repeating them."""
    import inspect

    from clayflow.campaigns.calibrate.friction import calibrate_friction
    from clayflow.campaigns.calibrate.normal import calibrate_normal
    from clayflow.campaigns.calibrate.realisations import calibrate_friction_realisations

    def api(function, name):
        return inspect.signature(function).parameters[name].default

    parser = build_parser()
    friction = parser.parse_args(["calibrate", "friction", "--target-mu", "0.2"])
    normal = parser.parse_args(["calibrate", "normal"])
    assert tuple(friction.bracket) == tuple(api(calibrate_friction, "bracket"))
    assert friction.tolerance == api(calibrate_friction, "tolerance")
    assert friction.held_out == api(calibrate_friction_realisations, "held_out")
    assert friction.jobs == api(calibrate_friction_realisations, "jobs")
    assert normal.tolerance == api(calibrate_normal, "tolerance")
    assert normal.max_iterations == api(calibrate_normal, "max_iterations")
