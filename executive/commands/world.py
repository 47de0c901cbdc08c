"""``executive world ...``: the world's checks against the paper, as tables or JSON."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path

from rich.table import Table

from ..configfile import (
    ConfigError,
    Problem,
    output_file_problem,
    output_folder_problem,
    positive_int,
    seed,
)
from ..world.reality import NOMINAL, Reality, load_reality, packaged_realities
from .diagnosis import reality_files


def reality_of(args: argparse.Namespace) -> Reality:
    if args.nominal:
        return NOMINAL
    return load_reality(list(reality_files(args.reality)))


def _cmd_imprecision(args: argparse.Namespace) -> dict:
    from ..experiments.imprecision import imprecision

    return imprecision(args.trials, reality_of(args), seed=args.seed, workers=args.workers,
                       progress=not args.json)


def _table_imprecision(result: dict) -> Table:
    table = Table(title=f"End-effector error over {result['trials']} targets "
                  "(ours | Dex-Net MM Table I), mm")
    for column in ("controller", "x", "y", "euclidean", "paper x", "paper y", "paper eucl."):
        table.add_column(column, justify="right")
    for name, row in result["controllers"].items():
        table.add_row(name, *(f"{row[k]:.1f}" for k in (
            "err_x_mm", "err_y_mm", "err_mm", "paper_err_x_mm", "paper_err_y_mm", "paper_err_mm")))
    return table


def _cmd_noise(args: argparse.Namespace) -> dict:
    from ..experiments.noise import depth_noise_study

    return depth_noise_study(reality_of(args), frames=args.frames, seed=args.seed)


def _table_noise(result: dict) -> Table:
    table = Table(title=f"Depth noise over {result['frames']} frames, 24 boxes")
    for column in ("where", "sigma (mm)", "paper (mm)"):
        table.add_column(column, justify="right")
    table.add_row("image centre", f"{result['sigma_center_mm']:.1f}",
                  f"{result['paper']['sigma_center_mm']:.0f}")
    table.add_row("image corners", f"{result['sigma_corner_mm']:.1f}",
                  f"{result['paper']['sigma_corner_mm']:.0f}")
    return table


def _cmd_objects(args: argparse.Namespace) -> dict:
    from ..world.catalogue.objects import BENCHMARK, MACHINE_SHOP

    return {"objects": [{"id": o.id, "name": o.name, "class": o.cls, "level": o.level,
                         "mass_kg": o.mass_kg, "size_m": list(o.size_m()),
                         "friction": o.friction} for o in MACHINE_SHOP + BENCHMARK]}


def _table_objects(result: dict) -> Table:
    table = Table(title="Object catalogue")
    for column in ("id", "name", "class", "level", "mass (kg)", "size (mm)"):
        table.add_column(column)
    for o in result["objects"]:
        size = " x ".join(f"{1e3 * s:.0f}" for s in o["size_m"])
        table.add_row(o["id"], o["name"], o["class"] or "-", str(o["level"] or "-"),
                      f"{o['mass_kg']:.3f}", size)
    return table


def _cmd_meshes(args: argparse.Namespace) -> dict:
    from pathlib import Path

    from ..world.catalogue import handmade

    out = Path(args.out) if args.out else handmade.MESH_DIR
    return {"written": [str(path) for path in handmade.build(out)]}


def _table_meshes(result: dict) -> Table:
    table = Table(title="Hand-made benchmark meshes written (surface and convex pieces)")
    table.add_column("file")
    for path in result["written"]:
        table.add_row(path)
    return table


def _cmd_speed(args: argparse.Namespace) -> dict:
    from ..experiments.speed import speed

    return speed(reality_of(args), seed=args.seed)


def _table_speed(result: dict) -> Table:
    table = Table(title="World speed (headless)")
    table.add_column("measure")
    table.add_column("value", justify="right")
    table.add_row("pick-and-place realtime factor", f"{result['realtime_factor']:.1f}x")
    table.add_row("simulated / wall seconds", f"{result['sim_s']:.1f} / {result['wall_s']:.2f}")
    table.add_row("object placed in its bin", "yes" if result["placed_in_bin"] else "no")
    table.add_row("ms per rendered 640x480 frame", f"{result['render_ms']:.0f}")
    return table


def _cmd_snapshot(args: argparse.Namespace) -> dict:
    from ..experiments.snapshot import snapshot

    return snapshot(Path(args.out), reality_of(args), seed=args.seed)


def _table_snapshot(result: dict) -> Table:
    table = Table(title="Snapshot")
    table.add_column("file")
    table.add_column("objects")
    table.add_row(result["out"], ", ".join(result["objects"]))
    return table


def _cmd_effects(args: argparse.Namespace) -> dict:
    from ..world.effects import BUILTIN

    reality = reality_of(args)
    return {"effects": [{"name": name, "class": cls.__name__,
                         "params": {k: {"default": cls(**{}).params[k], "prior": list(v)}
                                    for k, v in cls.prior.items()},
                         "source": " ".join((cls.__doc__ or "").split())}
                        for name, cls in BUILTIN.items()],
            "reality": list(reality.names)}


def _table_effects(result: dict) -> Table:
    table = Table(title=f"Reality effects (in force now: {', '.join(result['reality']) or 'none'})")
    for column in ("effect", "parameter", "default", "prior range"):
        table.add_column(column)
    for effect in result["effects"]:
        for i, (name, p) in enumerate(effect["params"].items()):
            table.add_row(effect["name"] if i == 0 else "", name, f"{p['default']:g}",
                          f"[{p['prior'][0]:g}, {p['prior'][1]:g}]")
    return table


def _cmd_check(args: argparse.Namespace) -> dict:
    from ..experiments.speed import speed

    reality = reality_of(args)
    result = speed(reality, seed=args.seed, frames=3)
    result["reality"] = list(reality.names)
    return result


def _checked(command: Callable[[argparse.Namespace], dict]
             ) -> Callable[[argparse.Namespace], dict]:
    """Return ``command`` preceded by the checks of its flags, before any world is built: the
    reality (every world command takes one, even where it does not use it) and ``--out``.
    A bad one raises ConfigError naming the flag."""

    def checked(args: argparse.Namespace) -> dict:
        reality_of(args)
        out = getattr(args, "out", None)
        if out is not None:
            check = output_folder_problem if args.world_command == "meshes" \
                else output_file_problem
            problem = check(out)
            if problem:
                raise ConfigError([Problem("<command line>", 0, 0, "--out", problem)])
        return command(args)

    checked.__doc__ = command.__doc__
    return checked


WORLD_COMMANDS = {
    "imprecision": (_cmd_imprecision, _table_imprecision,
                    "Table I: gripper pose error per controller"),
    "noise": (_cmd_noise, _table_noise, "Sect. IV-A: depth noise at the centre and corners"),
    "objects": (_cmd_objects, _table_objects, "the object catalogue"),
    "meshes": (_cmd_meshes, _table_meshes,
               "write the hand-made benchmark meshes (default: into the package)"),
    "speed": (_cmd_speed, _table_speed, "realtime factor of a pick-and-place, ms per frame"),
    "snapshot": (_cmd_snapshot, _table_snapshot, "a picture of what the robot sees"),
    "effects": (_cmd_effects, _table_effects, "the reality effects, their defaults and priors"),
    "check": (_cmd_check, _table_speed, "build the world and run one pick-and-place"),
}




def add_world_parser(commands: argparse._SubParsersAction) -> None:
    """Add ``world`` and its subcommands to the top-level parser."""
    world = commands.add_parser("world", help="check the simulated world against the paper")
    world_commands = world.add_subparsers(dest="world_command", required=True)
    for name, (_, _, help_text) in WORLD_COMMANDS.items():
        sub = world_commands.add_parser(name, help=help_text, description=help_text)
        sub.add_argument("--json", action="store_true", help="print JSON instead of a table")
        sub.add_argument("--seed", type=seed, default=0)
        sub.add_argument("--reality", action="append", metavar="FILE|NAME",
                         help=f"reality file(s), or one of {packaged_realities()} "
                         "(default: hsr)")
        sub.add_argument("--nominal", action="store_true",
                         help="the nominal simulation: no reality effects")
        if name == "imprecision":
            sub.add_argument("--trials", type=positive_int, default=25,
                             help="targets per controller")
            sub.add_argument("--workers", type=positive_int, default=1, help="processes")
        if name == "noise":
            sub.add_argument("--frames", type=positive_int, default=30)
        if name == "snapshot":
            sub.add_argument("--out", required=True, help="PNG file to write")
        if name == "meshes":
            sub.add_argument("--out", default=None, metavar="DIR",
                             help="folder to write into (default: the package's mesh folder)")
        sub.set_defaults(handler=_checked(WORLD_COMMANDS[name][0]),
                         table=WORLD_COMMANDS[name][1])
