"""hemiface from Python: facial asymmetry per video frame.

    import hemiface
    table, summary = hemiface.measure("video.mp4", tracker="dlib", measures=["procrustes"])
    landmarks = hemiface.Tracker("dlib").track(image)          # 68 x 2, or None
    hemiface.procrustes_asymmetry(landmarks)["procrustes_asym"]

measure() runs `hemiface measure` itself (the same C++ code path, not a re-implementation):
its values are the CLI's, its keyword options are the CLI's options (detect_upsample=1 is
--detect-upsample 1) and its errors carry the CLI's messages. See docs/python.md.
"""

import collections
import json
import numbers
import os
import shutil
import sys
import tempfile
import warnings

from . import _hemiface
from ._hemiface import (  # noqa: F401  (the exceptions are part of the API)
    _EXIT_INTERRUPTED,  # the exit codes of runs with incomplete results (framework/util/errors.h)
    _EXIT_NO_FACE,
    _EXIT_TRUNCATED,
    DataError,
    Error,
    InputError,
    ModelError,
    NoFaceError,
    OutputError,
    UsageError,
    __version__,
)

__all__ = [
    "measure", "Measurement", "Tracker", "procrustes_asymmetry", "Error", "UsageError", "InputError",
    "ModelError", "OutputError", "DataError", "NoFaceError", "TruncatedInputWarning", "__version__",
]


Measurement = collections.namedtuple("Measurement", ["table", "summary"])
Measurement.__doc__ = """measure()'s result: the per-frame table and summary.json as a dict."""


class TruncatedInputWarning(UserWarning):
    """The input ended well before the frame count its container announces (CLI exit code 7)."""


def _text(flag, value):
    if isinstance(value, bool):
        raise TypeError(f"option {flag}: True/False only for a switch, not inside a list")
    if isinstance(value, float):
        return repr(value)  # the shortest text that reads back as the same double
    if isinstance(value, (str, numbers.Integral)):
        return str(value)
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    raise TypeError(f"option {flag}: expected a number, text or path, got {type(value).__name__}")


def _option_args(options, named):
    """Keyword options as `hemiface measure` arguments: name_x=V is --name-x V; True is the
    switch --name-x, False or None leaves it out; a list or tuple repeats the option."""
    args = []
    for name, value in options.items():
        if name in named:
            raise TypeError(f"'{name}' is not an option here; {named[name]}")
        flag = "--" + name.replace("_", "-")
        if value is None or value is False:
            continue
        if value is True:
            args.append(flag)
        elif isinstance(value, (list, tuple)):
            for item in value:
                args += [flag, _text(flag, item)]
        else:
            args += [flag, _text(flag, value)]
    return args


def _path(what, value):
    if isinstance(value, (str, os.PathLike)):
        text = os.fspath(value)
        if isinstance(text, str) and text:
            return text
    raise TypeError(f"{what} must be a path (str or os.PathLike), got {value!r}")


def _as_table(table, as_dataframe):
    if as_dataframe is False:
        return table
    try:
        import pandas
    except ImportError:
        if as_dataframe:
            raise
        return table
    return pandas.DataFrame(table)


_MEASURE_NAMED = {
    "input": "give the video as measure()'s first argument",
    "out": "give the folder as out=",
    "tracker": "give it as tracker=",
    "measure": "give the measures as measures=[...]",
    "help": "see help(hemiface.measure) and 'hemiface measure --help'",
    "resume": "resume an interrupted run with the CLI (hemiface measure --resume); measure() returns every frame",
    "no_report": "give report=True for plots and report.html",
}


def measure(video, tracker="dlib", measures=("procrustes",), out=None, *, overwrite=False, report=False, quiet=True,
            as_dataframe=None, **options):
    """Tracks the face in every frame of `video` and measures it, as `hemiface measure` does.

    video: a video file or image folder (or, with tracker="replay", a landmark file).
    tracker: "dlib" (default), "aam", "asm" or "replay" (see `hemiface list`).
    measures: names ("procrustes", "texture", "movement") or "all"; a str is one name.
    out: folder for frames.csv and summary.json (kept); None: a temporary folder, removed.
    overwrite: replace results already in `out`. report: also write plots and report.html.
    quiet: no progress line on stderr. as_dataframe: None gives a pandas DataFrame when pandas
    is importable, else a dict; True requires pandas; False always gives the dict.
    **options: any other option of `hemiface measure --help`, e.g. detect_upsample=1,
    procrustes_regions=["eyes", "mouth"], pose_correction="none", model="my.dat".

    Returns Measurement(table, summary): `table` has frames.csv's columns (frame, timestamp,
    success, confidence, x_0.., y_0.., the measures' columns) at full precision, NaN where
    frames.csv is empty, and "message" (why a frame has no face); `summary` is summary.json.
    The GIL is released while the video is tracked and measured. Ctrl-C stops the run after
    the frame at hand and raises KeyboardInterrupt.

    Raises UsageError (a ValueError) for bad options or names, InputError / OutputError
    (OSErrors), ModelError, DataError with the CLI's message; NoFaceError when no frame has a
    face (its .table and .summary hold the frames' reasons). Warns TruncatedInputWarning when
    the input ends early (the results cover the frames decoded).
    """
    video = _path("video", video)
    if not isinstance(tracker, str):
        raise TypeError(f"tracker must be a name (str), got {tracker!r}")
    if isinstance(measures, str):
        measures = [measures]
    try:
        measures = list(measures)
    except TypeError:
        raise TypeError(f"measures must be a name or a list of names, got {measures!r}") from None
    if not measures or not all(isinstance(m, str) and m for m in measures):
        raise TypeError(f"measures must be a name or a non-empty list of names, got {measures!r}")
    if as_dataframe not in (None, True, False):
        raise TypeError(f"as_dataframe must be None, True or False, got {as_dataframe!r}")
    args = [video, "--tracker", tracker, "--measure", ",".join(measures)]
    if overwrite:
        args.append("--overwrite")
    if quiet:
        args.append("--quiet")
    if not report:
        args.append("--no-report")
    args += _option_args(options, _MEASURE_NAMED)
    temporary = None
    if out is None:
        temporary = tempfile.mkdtemp(prefix="hemiface-")
        out = temporary
    else:
        out = _path("out", out)
    args += ["--out", out]
    try:
        code, stdout, stderr, table = _hemiface._measure(args)
        with open(os.path.join(out, "summary.json"), encoding="utf-8") as f:
            summary = json.load(f)
    finally:
        if temporary:
            shutil.rmtree(temporary, ignore_errors=True)
    if not quiet:
        sys.stdout.write(stdout)
    message = stderr.strip().splitlines()[-1] if stderr.strip() else f"hemiface measure exit code {code}"
    if message.startswith("hemiface: "):
        message = message[len("hemiface: "):]
    table = _as_table(table, as_dataframe)
    if code == _EXIT_TRUNCATED:
        warnings.warn(message, TruncatedInputWarning, stacklevel=2)
    elif code == _EXIT_NO_FACE:
        error = NoFaceError(message)
        error.table, error.summary = table, summary
        raise error
    elif code == _EXIT_INTERRUPTED:
        raise KeyboardInterrupt(message)
    elif code != 0:
        raise Error(message)
    return Measurement(table, summary)


_TRACKER_NAMED = {
    "tracker": "give the tracker's name as Tracker()'s first argument",
    "help": "see help(hemiface.Tracker) and 'hemiface measure --help'",
}


class Tracker:
    """A tracker configured as `hemiface measure` configures it.

        tracker = hemiface.Tracker("dlib", detect_upsample=1)
        landmarks = tracker.track(image)   # numpy (68, 2) float64 x, y in pixels, or None

    name: "dlib", "aam", "asm" or "replay"; **options: that tracker's options of
    `hemiface measure --help` (model="...", face="largest", verify_interval=10, ...).
    Images given one after another are tracked as a video (each frame follows the face of the
    one before); pass new_sequence=True for an unrelated photo. UsageError for an unknown
    tracker or option, ModelError when the model does not load.
    """

    def __init__(self, name="dlib", **options):
        if not isinstance(name, str):
            raise TypeError(f"tracker name must be a str, got {name!r}")
        self._tracker = _hemiface._Tracker(["--tracker", name] + _option_args(options, _TRACKER_NAMED))
        self.name = name

    def track(self, image, new_sequence=False):
        """Landmarks of the face in `image` (numpy uint8, H x W x 3 BGR as cv2.imread gives, or
        H x W grey): a (num_points, 2) float64 array, or None when there is no usable face
        (then .message says why). The GIL is released while it tracks."""
        return self._tracker.track(image, bool(new_sequence))

    @property
    def message(self):
        """Why the last track() gave None ("" after a success)."""
        return self._tracker.message

    @property
    def confidence(self):
        """The last track()'s confidence in [0, 1] (its meaning is the tracker's; 0 without a face)."""
        return self._tracker.confidence

    @property
    def scheme(self):
        """The landmark scheme's name ("ibug68")."""
        return self._tracker.scheme

    def describe(self):
        """Everything that determines the results (options, model path and SHA-256), as in summary.json."""
        return self._tracker.describe()


def procrustes_asymmetry(landmarks, regions=None, points=None, weights=None, include_midline=True):
    """The procrustes measure of one face: the subject's right half reflected and aligned to
    the left half (rotation with det +1), RMS residual. landmarks: 68 x 2 (iBUG 68, x and y in
    pixels). Returns {"procrustes_asym_px": px, "procrustes_asym": per inter-ocular distance,
    "procrustes_asym_<region>": ...}. regions / points: the points taking part (default all);
    weights: {region: weight}; include_midline: pair midline points with themselves.
    ValueError / TypeError for a wrong shape, type or a non-finite point; UsageError for an
    unknown region; DataError when the face gives no value (e.g. all points equal)."""
    regions = [] if regions is None else regions
    points = [] if points is None else points
    weights = {} if weights is None else weights
    if isinstance(regions, str):
        regions = [regions]
    if not all(isinstance(r, str) for r in regions):
        raise TypeError(f"regions must be names (str), got {regions!r}")
    if not all(isinstance(p, numbers.Integral) and not isinstance(p, bool) for p in points):
        raise TypeError(f"points must be point indices (int), got {points!r}")
    if not isinstance(weights, dict):
        raise TypeError(f"weights must be a dict {{region: weight}}, got {weights!r}")
    return _hemiface._procrustes_asymmetry(landmarks, list(regions), [int(p) for p in points], dict(weights),
                                           bool(include_midline))
