"""Presenters of run results: what a run folder shows (curves.csv, summary.json, figures,
report.md), written from a results object of :mod:`clayflow.analysis`.

``figures=False`` leaves the figures out (calibration iterates); the report is written either
way and links the figures that exist.
"""

from __future__ import annotations

from pathlib import Path

from clayflow.present.report import (approach_report_lines, assembly_report_lines,
                                     shear_report_lines, write_report)
from clayflow.store import write_csv, write_json


def _scene(scene: dict | None, folder, title: str) -> list[Path]:
    """The run's scene picture (PNG linked, SVG beside it), where its data file was found."""
    if scene is None:
        return []
    from clayflow.present.pictures import scene_picture

    return scene_picture(scene["xyz"], scene["types"], scene["mol"], float(scene["diameter_um"][0]),
                         folder.figures / "scene.png", title)[:1]


def _relative(folder, figures) -> list[str]:
    return [str(Path(p).relative_to(folder.path)) for p in figures]


def present_approach(analysis, folder, figures: bool = True) -> list[Path]:
    """curves.csv, the approach figure, report.md and summary.json of an approach run."""
    from clayflow.present.figures import approach_figure

    write_csv(folder.path / "curves.csv", analysis.columns, analysis.rows)
    drawn = ([approach_figure({folder.path.name: analysis.curves}, folder.figures / "approach.png")]
             + _scene(analysis.scene, folder, f"{analysis.inputs['interaction']}, first case, "
                      "at the start")
             if figures else [])
    write_report(folder.path / "report.md",
                 approach_report_lines(folder.path, analysis.inputs,
                                       {folder.path.name: analysis}, drawn))
    write_json(folder.path / "summary.json",
               {**analysis.summary(), "figures": _relative(folder, drawn)})
    return drawn


def present_shear(analysis, folder, figures: bool = True) -> list[Path]:
    """curves.csv, the shear curves and envelope figures, report.md and summary.json."""
    from clayflow.present.figures import envelope_figure, shear_curves_figure

    write_csv(folder.path / "curves.csv", analysis.columns, analysis.rows)
    drawn = ([shear_curves_figure(analysis.curves, folder.figures / "shear_curves.png"),
              envelope_figure({folder.path.name: analysis}, folder.figures / "envelope.png")]
             + _scene(analysis.scene, folder, "shear scene at the start (cropped as run)")
             if figures else [])
    write_report(folder.path / "report.md",
                 shear_report_lines(folder.path, analysis.inputs, {folder.path.name: analysis},
                                    drawn, resolved=analysis.resolved))
    write_json(folder.path / "summary.json",
               {**analysis.summary(), "figures": _relative(folder, drawn)})
    return drawn


def present_assembly(analysis, folder, figures: bool = True) -> list[Path]:
    """curves.csv, fabric.csv, the assembly figure, report.md and summary.json."""
    from clayflow.present.assembly_figures import assembly_figure
    from clayflow.present.pictures import assembly_picture

    write_csv(folder.path / "curves.csv", list(analysis.curves), analysis.rows)
    write_csv(folder.path / "fabric.csv", analysis.fabric_columns, analysis.frames)
    drawn = ([assembly_figure(analysis.kind, analysis.curves, analysis.frames,
                              folder.figures / "assembly.png"),
              assembly_picture(analysis.final_state["xyz"], analysis.final_state["mol"],
                               analysis.final_state["normals"], folder.figures / "final-state.png",
                               f"{analysis.kind}: the final state")[0]] if figures else [])
    write_report(folder.path / "report.md",
                 assembly_report_lines(analysis, analysis.inputs, drawn))
    write_json(folder.path / "summary.json",
               {**analysis.summary(), "figures": _relative(folder, drawn)})
    return drawn


def present_two_spheres(analysis, folder, figures: bool = True) -> list[Path]:
    """summary.json with every distance's record."""
    write_json(folder.path / "summary.json", analysis.summary())
    return []


def present_oedometer(analysis, folder, figures: bool = True) -> list[Path]:
    """What :func:`present_assembly` writes, and stages.csv (the per-stage table), the
    e-log sigma and K0 figure, the stage table and indices in report.md and summary.json."""
    from clayflow.present.assembly_figures import oedometer_figure
    from clayflow.present.report import oedometer_report_lines

    drawn = present_assembly(analysis, folder, figures)
    write_csv(folder.path / "stages.csv", analysis.stage_columns, analysis.stages)
    indices = analysis.results["oedometer"]
    if figures:
        drawn.append(oedometer_figure(analysis.stages, indices, folder.figures / "oedometer.png"))
    write_report(folder.path / "report.md",
                 oedometer_report_lines(analysis, indices, drawn)
                 + assembly_report_lines(analysis, analysis.inputs, drawn)[3:])
    write_json(folder.path / "summary.json",
               {**analysis.summary(), "figures": _relative(folder, drawn)})
    return drawn
