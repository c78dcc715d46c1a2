"""Batch job files (JSON or YAML): parsed into frozen, picklable dataclasses, every value checked.

A job is untrusted input: unknown keys, wrong types and out-of-range values fail with one line
naming the file and the JSON pointer of the value (AssetError). The schema is in docs/data.md.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from froxel.batch.outputs import HDR_FORMATS, check_outputs
from froxel.errors import AssetError
from froxel.scene.semantics import parse_class

MAX_JOB_BYTES = 16 << 20
MAX_FRAMES = 10_000_000
MAX_VIEWS = 1_000_000  # views one camera entry may generate
MAX_SIZE = 16384
RENDERER_KEYS = ("technique", "brdf", "diffuse", "tonemap", "shadows", "exposure", "background")


# --- parsed job ---------------------------------------------------------------------------------
@dataclass(frozen=True)
class Lens:
    """Intrinsics of generated views: a vertical field of view, or K at the job's image size."""

    yfov_deg: float = 40.0
    K: tuple[tuple[float, ...], ...] | None = None
    near: float | None = None  # None: from the scene's size (as automatic framing does)
    far: float | None = None  # None: infinite


@dataclass(frozen=True)
class GltfCameras:
    """The scene's glTF cameras: all of them, or the one at ``index``."""

    index: int | None = None


@dataclass(frozen=True)
class AutoCamera:
    """froxel's automatic framing (the whole scene from the front, slightly above)."""


@dataclass(frozen=True)
class PoseCamera:
    """An explicit camera: K (or the lens's field of view) and world_from_camera, OpenCV axes."""

    world_from_camera: tuple[tuple[float, ...], ...]
    lens: Lens


@dataclass(frozen=True)
class LookAtCamera:
    eye: tuple[float, float, float]
    target: tuple[float, float, float]
    up: tuple[float, float, float]
    lens: Lens


@dataclass(frozen=True)
class OrbitCameras:
    """``count`` views evenly spaced in azimuth about +Y around ``target`` (None: the scene's
    centre), at ``elevation_deg``; ``distance`` None frames the scene's bounding sphere."""

    count: int
    elevation_deg: float
    start_deg: float
    distance: float | None
    target: tuple[float, float, float] | None
    lens: Lens


@dataclass(frozen=True)
class RandomCameras:
    """``count`` views from directions uniform on the sphere (or the upper hemisphere, +Y),
    at distances uniform in ``distance`` (None: framing the scene), looking at ``target``."""

    count: int
    hemisphere: bool
    distance: tuple[float, float] | None
    target: tuple[float, float, float] | None
    lens: Lens


CameraSpec = GltfCameras | AutoCamera | PoseCamera | LookAtCamera | OrbitCameras | RandomCameras


@dataclass(frozen=True)
class SceneSpec:
    source: str  # builtin:NAME or an absolute file path
    name: str
    allow_paths: tuple[str, ...] = ()
    labels: tuple[tuple[str, str | int], ...] = ()  # node name -> semantic class


@dataclass(frozen=True)
class EnvSpec:
    spec: str  # an Environment spec with file paths made absolute
    intensity: float = 1.0
    rotation_deg: float = 0.0


@dataclass(frozen=True)
class AddedLight:
    type: str  # directional, point, spot
    color: tuple[float, float, float]
    intensity: float
    position: tuple[float, float, float]
    direction: tuple[float, float, float]  # where the light travels (directional, spot)
    range: float | None = None
    inner_cone_deg: float = 0.0
    outer_cone_deg: float = 45.0


@dataclass(frozen=True)
class LightSetup:
    name: str = "scene"
    scene_lights: bool = True
    default_light: str = "auto"
    add: tuple[AddedLight, ...] = ()


@dataclass(frozen=True)
class Job:
    source: Path | None  # the job file (None for jobs built in Python)
    document: Any = field(compare=False, repr=False)  # the parsed JSON/YAML, for job.json
    output: Path
    size: tuple[int, int]
    seed: int
    scenes: tuple[SceneSpec, ...]
    cameras: tuple[CameraSpec, ...]
    environments: tuple[EnvSpec, ...]
    lights: tuple[LightSetup, ...]
    times: tuple[float, ...]
    outputs: tuple[str, ...]
    renderer: tuple[tuple[str, Any], ...]
    hdr_format: str = "exr"
    classes: tuple[tuple[str, int], ...] = ()

    @property
    def base_dir(self) -> Path:
        return Path.cwd() if self.source is None else self.source.parent


# --- reading ----------------------------------------------------------------------------------
def load_job(path: str | Path, *, output: str | Path | None = None) -> Job:
    """Parse a job file (``.json``, ``.yaml`` or ``.yml``); ``output`` overrides its output."""
    p = Path(path)
    if not p.is_file():
        raise AssetError("no such job file (or not a regular file)", path=p)
    if p.stat().st_size > MAX_JOB_BYTES:
        raise AssetError(f"job file larger than {MAX_JOB_BYTES >> 20} MiB", path=p)
    text = p.read_bytes()
    if p.suffix.lower() in (".yaml", ".yml"):
        import yaml

        try:
            document = yaml.load(text, Loader=_loader())  # a SafeLoader
        except yaml.YAMLError as exc:
            mark = getattr(exc, "problem_mark", None)
            where = f" (line {mark.line + 1}, column {mark.column + 1})" if mark else ""
            problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
            raise AssetError(f"invalid YAML{where}: {problem}", path=p) from None
        except RecursionError:
            raise AssetError("YAML nested too deeply", path=p) from None
    elif p.suffix.lower() == ".json":
        try:
            document = json.loads(text)
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise AssetError(f"invalid JSON: {exc}", path=p) from None
        except RecursionError:
            raise AssetError("JSON nested too deeply", path=p) from None
    else:
        raise AssetError("a job file must end in .json, .yaml or .yml", path=p)
    return parse_job(document, source=p.resolve(), output=output)


def _loader() -> Any:
    """PyYAML's SafeLoader without aliases: a job has no use for them, and nested aliases
    expand exponentially ("billion laughs") once the job is compared or written out."""
    import yaml

    class NoAliasLoader(yaml.SafeLoader):
        def compose_node(self, parent: Any, index: Any) -> Any:
            if self.check_event(yaml.AliasEvent):
                mark = self.peek_event().start_mark
                raise yaml.composer.ComposerError(None, None, "aliases are not allowed", mark)
            return super().compose_node(parent, index)

    return NoAliasLoader


def parse_job(
    document: Any, *, source: Path | None = None, output: str | Path | None = None
) -> Job:
    """A job from its parsed document (a dict as in a job file); relative paths are relative to
    the job file's folder (or the working directory)."""
    root = _At(document, "", source)
    root.keys(
        "output", "size", "seed", "scenes", "cameras", "environments", "lights", "times",
        "outputs", "renderer", "hdr_format", "classes",
    )  # fmt: skip
    base = Path.cwd() if source is None else source.parent
    out = Path(output) if output is not None else base / root.at("output").string()
    size = root.size("size", (640, 480))
    scenes = tuple(_scene(s, base) for s in root.items("scenes", required=True))
    names = [s.name for s in scenes]
    for i, name in enumerate(names):
        if name in names[:i]:
            raise root.at("scenes").at(i).error(f"two scenes are named {name!r}; name them")
    cameras = tuple(_camera(c) for c in root.items("cameras", default=["gltf"]))
    envs = tuple(
        e for item in root.items("environments", default=["sky"]) for e in _envs(item, base)
    )
    lights = tuple(_light_setup(item) for item in root.items("lights", default=["scene"]))
    times = tuple(t.number() for t in root.items("times", default=[0.0]))
    outputs_node = root.at("outputs")
    outputs = tuple(o.string() for o in root.items("outputs", default=["color"]))
    try:
        check_outputs(outputs)
    except ValueError as exc:
        raise outputs_node.error(str(exc)) from None
    renderer = _renderer(root.at("renderer"))
    classes_node = root.at("classes")
    classes = []
    for name, value in classes_node.mapping().items():
        cid = value.integer(lo=1, hi=2**32 - 1)
        classes.append((name, cid))
    job = Job(
        source=source,
        document=document,
        output=out,
        size=size,
        seed=root.at("seed").integer(0, lo=0, hi=2**63 - 1),
        scenes=scenes,
        cameras=cameras,
        environments=envs,
        lights=lights,
        times=times,
        outputs=outputs,
        renderer=renderer,
        hdr_format=root.at("hdr_format").choice(HDR_FORMATS, "exr"),
        classes=tuple(classes),
    )
    return job


class _At:
    """A value of the job document, its JSON pointer and the file, for one-line errors."""

    def __init__(self, value: Any, pointer: str, path: Path | None, present: bool = True) -> None:
        self.value, self.pointer, self.path, self.present = value, pointer, path, present

    def error(self, message: str) -> AssetError:
        return AssetError(message, path=self.path or "<job>", pointer=self.pointer or "/")

    def at(self, key: str | int) -> _At:
        token = str(key).replace("~", "~0").replace("/", "~1")
        if isinstance(self.value, dict) and key in self.value:
            return _At(self.value[key], f"{self.pointer}/{token}", self.path)
        if isinstance(self.value, list) and isinstance(key, int) and key < len(self.value):
            return _At(self.value[key], f"{self.pointer}/{token}", self.path)
        return _At(None, f"{self.pointer}/{token}", self.path, present=False)

    def keys(self, *allowed: str) -> None:
        if not isinstance(self.value, dict):
            raise self.error(f"expected a mapping, found {_kind(self.value)}")
        unknown = [k for k in self.value if k not in allowed]
        if unknown:
            raise self.at(str(unknown[0])).error(
                f"unknown key {unknown[0]!r} (allowed: {', '.join(allowed)})"
            )

    def _need(self, default: Any) -> Any:
        if not self.present or self.value is None:
            if default is None:
                raise self.error("required value is missing")
            return default
        return self.value

    def number(
        self, default: float | None = None, *, lo: float = -math.inf, hi: float = math.inf
    ) -> float:
        value = self._need(default)
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.error(f"expected a number, found {_kind(value)}")
        x = float(value)
        if not math.isfinite(x) or not lo <= x <= hi:
            raise self.error(f"{value!r} is outside [{lo}, {hi}]")
        return x

    def integer(self, default: int | None = None, *, lo: int = 0, hi: int = 2**31 - 1) -> int:
        value = self._need(default)
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(f"expected an integer, found {_kind(value)}")
        if not lo <= value <= hi:
            raise self.error(f"{value} is outside [{lo}, {hi}]")
        return int(value)

    def string(self, default: str | None = None) -> str:
        value = self._need(default)
        if not isinstance(value, str) or not value.strip():
            raise self.error(f"expected a non-empty string, found {_kind(value)}")
        return value

    def boolean(self, default: bool) -> bool:
        value = self._need(default)
        if not isinstance(value, bool):
            raise self.error(f"expected true or false, found {_kind(value)}")
        return value

    def choice(self, options: Sequence[str], default: str | None = None) -> str:
        value = self.string(default)
        if value not in options:
            raise self.error(f"{value!r} is not one of {', '.join(options)}")
        return value

    def items(
        self, key: str, *, default: list[Any] | None = None, required: bool = False
    ) -> list[_At]:
        node = self.at(key)
        if not node.present or node.value is None:
            if required:
                raise node.error("required list is missing")
            return [_At(v, f"{node.pointer}/{i}", self.path) for i, v in enumerate(default or [])]
        if not isinstance(node.value, list) or not node.value:
            raise node.error(f"expected a non-empty list, found {_kind(node.value)}")
        return [node.at(i) for i in range(len(node.value))]

    def mapping(self) -> dict[str, _At]:
        if not self.present or self.value is None:
            return {}
        if not isinstance(self.value, dict):
            raise self.error(f"expected a mapping, found {_kind(self.value)}")
        for k in self.value:
            if not isinstance(k, str):
                raise self.error(f"keys must be strings, found {_kind(k)}")
        return {k: self.at(k) for k in self.value}

    def vector(self, n: int, default: Sequence[float] | None = None) -> tuple[float, ...]:
        if default is not None and (not self.present or self.value is None):
            return tuple(float(v) for v in default)
        value = self._need(None)
        if not isinstance(value, list) or len(value) != n:
            raise self.error(f"expected a list of {n} numbers, found {_kind(value)}")
        return tuple(self.at(i).number() for i in range(n))

    def vec3(self, default: Sequence[float] | None = None) -> tuple[float, float, float]:
        x, y, z = self.vector(3, default)
        return x, y, z

    def matrix(self, rows: int, cols: int) -> tuple[tuple[float, ...], ...]:
        value = self._need(None)
        if not isinstance(value, list) or len(value) != rows:
            raise self.error(f"expected a {rows}x{cols} matrix (a list of {rows} rows)")
        return tuple(self.at(i).vector(cols) for i in range(rows))

    def size(self, key: str, default: tuple[int, int]) -> tuple[int, int]:
        node = self.at(key)
        if not node.present:
            return default
        value = node.value
        if isinstance(value, str):
            try:
                w, h = (int(v) for v in value.lower().split("x"))
            except ValueError:
                raise node.error(f"size must look like 640x480, not {value!r}") from None
        elif isinstance(value, list) and len(value) == 2:
            w, h = node.at(0).integer(lo=1, hi=MAX_SIZE), node.at(1).integer(lo=1, hi=MAX_SIZE)
        else:
            raise node.error("size must be [W, H] or 'WxH'")
        if not (1 <= w <= MAX_SIZE and 1 <= h <= MAX_SIZE):
            raise node.error(f"size {w}x{h} is outside 1..{MAX_SIZE}")
        return w, h


def _kind(value: Any) -> str:
    if value is None:
        return "nothing"
    return {dict: "a mapping", list: "a list", str: "a string", bool: "a boolean"}.get(
        type(value), "a number" if isinstance(value, int | float) else type(value).__name__
    )


def _path(base: Path, text: str) -> str:
    p = Path(text).expanduser()
    return str(p if p.is_absolute() else (base / p).resolve())


def _scene(node: _At, base: Path) -> SceneSpec:
    if isinstance(node.value, str):
        node = _At({"source": node.value}, node.pointer, node.path)
        spec = node.at("source")
    else:
        node.keys("source", "name", "allow_paths", "classes")
        spec = node.at("source")
    text = spec.string()
    source = text if text.startswith("builtin:") else _path(base, text)
    if text.startswith("builtin:"):
        from froxel.scene.builtin import BUILTIN_SCENES

        if text[8:] not in BUILTIN_SCENES:
            raise spec.error(f"no built-in scene {text[8:]!r} (have: {', '.join(BUILTIN_SCENES)})")
    elif not Path(source).is_file():
        raise spec.error(f"no such scene file: {source}")
    default_name = text.split(":", 1)[1] if text.startswith("builtin:") else Path(text).stem
    name = node.at("name").string(default_name)
    if "/" in name or "\\" in name or name.startswith("."):
        raise node.at("name").error(f"scene name {name!r} must be a plain file name")
    allow = tuple(_path(base, a.string()) for a in node.items("allow_paths", default=[]))
    labels = []
    for key, value in node.at("classes").mapping().items():
        try:
            labels.append((key, parse_class(value.value)))
        except ValueError as exc:
            raise value.error(str(exc)) from None
    return SceneSpec(source, name, allow, tuple(labels))


CAMERA_KINDS = ("gltf", "auto", "pose", "look_at", "orbit", "random")


def _lens(node: _At) -> Lens:
    k = node.at("K")
    near = node.at("near").number(0.05, lo=1e-9) if node.at("near").present else None
    far = node.at("far").number(lo=1e-9) if node.at("far").present else None
    if near is not None and far is not None and far <= near:
        raise node.at("far").error("far must be greater than near")
    if k.present:
        if node.at("yfov").present:
            raise node.at("yfov").error("give yfov or K, not both")
        K = k.matrix(3, 3)
        if K[0][0] <= 0 or K[1][1] <= 0 or K[1][0] != 0 or K[2] != (0.0, 0.0, 1.0):
            raise k.error("K must look like [[fx, s, cx], [0, fy, cy], [0, 0, 1]], fx, fy > 0")
        return Lens(K=K, near=near, far=far)
    return Lens(node.at("yfov").number(40.0, lo=1e-3, hi=179.0), None, near, far)


_LENS_KEYS = ("yfov", "K", "near", "far")


def _camera(node: _At) -> CameraSpec:
    if isinstance(node.value, str):
        node = _At({"type": node.value}, node.pointer, node.path)
    if not isinstance(node.value, dict):
        raise node.error(f"expected a camera (a mapping or a type name), found {_kind(node.value)}")
    kind = node.at("type").choice(CAMERA_KINDS)
    if kind == "gltf":
        node.keys("type", "index")
        index = node.at("index")
        return GltfCameras(index.integer() if index.present else None)
    if kind == "auto":
        node.keys("type")
        return AutoCamera()
    if kind == "pose":
        node.keys("type", "world_from_camera", "camera_from_world", "convention", *_LENS_KEYS)
        has_wfc, has_cfw = (
            node.at("world_from_camera").present,
            node.at("camera_from_world").present,
        )
        if has_wfc == has_cfw:
            raise node.error("give exactly one of world_from_camera and camera_from_world")
        key = "world_from_camera" if has_wfc else "camera_from_world"
        m = np.array(node.at(key).matrix(4, 4))
        from froxel.scene.camera import OPENCV_FROM_OPENGL, rigid

        try:
            m = rigid(m, key)
        except ValueError as exc:
            raise node.at(key).error(str(exc)) from None
        wfc = m if has_wfc else np.linalg.inv(m)
        if node.at("convention").choice(("opencv", "opengl"), "opencv") == "opengl":
            wfc = wfc @ OPENCV_FROM_OPENGL
        return PoseCamera(tuple(tuple(float(v) for v in row) for row in wfc), _lens(node))
    if kind == "look_at":
        node.keys("type", "eye", "target", "up", *_LENS_KEYS)
        eye, target = node.at("eye").vec3(), node.at("target").vec3()
        up = node.at("up").vec3((0.0, 1.0, 0.0))
        if np.linalg.norm(np.subtract(eye, target)) < 1e-9:
            raise node.at("target").error("target must differ from eye")
        return LookAtCamera(eye, target, up, _lens(node))
    count = node.at("count").integer(lo=1, hi=MAX_VIEWS)
    target_node = node.at("target")
    aim = target_node.vec3() if target_node.present else None
    if kind == "orbit":
        node.keys("type", "count", "elevation", "start", "distance", "target", *_LENS_KEYS)
        distance_node = node.at("distance")
        return OrbitCameras(
            count,
            node.at("elevation").number(20.0, lo=-89.9, hi=89.9),
            node.at("start").number(0.0),
            distance_node.number(lo=1e-9) if distance_node.present else None,
            aim,
            _lens(node),
        )
    node.keys("type", "count", "hemisphere", "distance", "target", *_LENS_KEYS)
    hemisphere = node.at("hemisphere").boolean(False)
    distance_node = node.at("distance")
    distance: tuple[float, float] | None = None
    if distance_node.present:
        if isinstance(distance_node.value, list):
            lo, hi = distance_node.vector(2)
        else:
            lo = hi = distance_node.number()
        if not 0 < lo <= hi:
            raise distance_node.error("distance must be a number or [min, max] with 0 < min <= max")
        distance = (lo, hi)
    return RandomCameras(count, hemisphere, distance, aim, _lens(node))


def _envs(node: _At, base: Path) -> Iterator[EnvSpec]:
    if isinstance(node.value, str):
        node = _At({"spec": node.value}, node.pointer, node.path)
    node.keys("spec", "intensity", "rotation", "rotations")
    text = node.at("spec").string().strip()
    from froxel.scene.environment import Environment

    spec = _path(base, text) if Path(text).suffix.lower() in (".hdr", ".exr") else text
    try:
        Environment.parse(spec)
    except (ValueError, AssetError) as exc:
        raise node.at("spec").error(str(exc)) from None
    intensity = node.at("intensity").number(1.0, lo=0.0)
    if node.at("rotation").present and node.at("rotations").present:
        raise node.error("give rotation or rotations, not both")
    if node.at("rotations").present:
        rotations = [r.number() for r in node.items("rotations")]
    else:
        rotations = [node.at("rotation").number(0.0)]
    for r in rotations:
        yield EnvSpec(spec, intensity, r)


def _light_setup(node: _At) -> LightSetup:
    if node.value == "scene":
        return LightSetup()
    node.keys("name", "scene_lights", "default_light", "add")
    added = []
    for item in node.items("add", default=[]):
        item.keys("type", "color", "intensity", "position", "direction", "target", "range",
                  "inner_cone", "outer_cone")  # fmt: skip
        kind = item.at("type").choice(("directional", "point", "spot"))
        position = item.at("position").vec3((0.0, 0.0, 0.0))
        if item.at("target").present:
            if item.at("direction").present:
                raise item.error("give direction or target, not both")
            direction = tuple(np.subtract(item.at("target").vec3(), position).tolist())
        else:
            direction = item.at("direction").vec3((0.0, -1.0, 0.0))
        if np.linalg.norm(direction) < 1e-9:
            raise item.error("the light's direction is zero")
        outer = item.at("outer_cone").number(45.0, lo=0.0, hi=90.0)
        range_node = item.at("range")
        added.append(
            AddedLight(
                kind,
                item.at("color").vec3((1.0, 1.0, 1.0)),
                item.at("intensity").number(1.0, lo=0.0),
                position,
                direction,
                range_node.number(lo=1e-9) if range_node.present else None,
                item.at("inner_cone").number(0.0, lo=0.0, hi=outer),
                outer,
            )
        )
    return LightSetup(
        node.at("name").string("lights"),
        node.at("scene_lights").boolean(True),
        _default_light(node.at("default_light")),
        tuple(added),
    )


def _default_light(node: _At) -> str:
    # YAML 1.1 reads a bare on / off as a boolean.
    if isinstance(node.value, bool):
        return "on" if node.value else "off"
    return node.choice(("auto", "on", "off"), "auto")


def _renderer(node: _At) -> tuple[tuple[str, Any], ...]:
    from froxel.render import BRDF_MODELS, DIFFUSE_MODELS, SHADOW_MODES, TECHNIQUES, TONEMAPPERS
    from froxel.scene.environment import Background

    if not node.present:
        return ()
    node.keys(*RENDERER_KEYS)
    out: list[tuple[str, Any]] = []
    for key, choices in (
        ("technique", TECHNIQUES),
        ("brdf", BRDF_MODELS),
        ("diffuse", DIFFUSE_MODELS),
        ("tonemap", TONEMAPPERS),
        ("shadows", SHADOW_MODES),
    ):
        if node.at(key).present:
            out.append((key, node.at(key).choice(list(choices))))
    if node.at("exposure").present:
        out.append(("exposure", node.at("exposure").number(lo=-100.0, hi=100.0)))
    if node.at("background").present:
        text = node.at("background").string()
        try:
            Background.parse(text)
        except ValueError as exc:
            raise node.at("background").error(str(exc)) from None
        out.append(("background", text))
    return tuple(out)
