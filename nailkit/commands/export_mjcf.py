"""``nailkit export-mjcf``: write a design's force-validation fixture as MJCF (SI units).

Both jaws' nails are fixed in the world: jaw A's contact plane at x = 0, jaw B's at x = d, the
points O at z = 0, the cable axis along y, gravity along -z; no cable. Open it with
``python -m mujoco.viewer --mjcf scene.xml``.
"""

from __future__ import annotations


def add_arguments(parser) -> None:
    from nailkit.flags import facet_angle, out_path, positive
    from nailkit.limits import MIN_FACET_ANGLE_DEG

    parser.add_argument("--design", required=True, metavar="D.toml", help="design TOML file or shipped design name")
    parser.add_argument(
        "--stroke", type=positive, required=True, metavar="MM", help="stroke d: separation of the jaw planes"
    )
    parser.add_argument("--out", type=out_path, required=True, metavar="scene.xml", help="MJCF file to write")
    parser.add_argument(
        "--facet-angle", type=facet_angle, metavar="DEG",
        help=f"facet angle of the collision boxes, at least {MIN_FACET_ANGLE_DEG:g} (default: the design's)",
    )


def run(args) -> int:
    from nailkit.geometry.design import load_design
    from nailkit.sim.force_validation import ValidationSettings
    from nailkit.sim.mjcf_export import export_fixture
    from nailkit.units import mm_to_m

    design = load_design(args.design)
    path = export_fixture(design, args.stroke, args.out, ValidationSettings(facet_angle_deg=args.facet_angle))
    print(
        f"wrote {path}: {design.name} at stroke {args.stroke:g} mm (jaw A plane x = 0, jaw B plane x = "
        f"{mm_to_m(args.stroke):g} m)"
    )
    return 0
