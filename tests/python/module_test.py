"""The Python module against the CLI: the same pipeline, so the same values (to 1e-9), the same
options and the same error messages; the Tracker and procrustes_asymmetry on numpy arrays; bad
input as exceptions; the GIL released while measuring.

Environment (set by CTest, tests/python/CMakeLists.txt, and by scripts/test-package.sh):
  HEMIFACE_EXECUTABLE   the hemiface binary to compare with
  HEMIFACE_DEMO_VIDEO   the demo video (scripts/make_demo_video.sh)
  HEMIFACE_SOURCE_DIR   the source tree (for scripts/make_demo_video.sh)
  HEMIFACE_TEST_DIR     a folder for the test's files
  HEMIFACE_EXPECT_MODULE_DIR  optional: the folder `import hemiface` must come from
"""
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time

import numpy as np
import pytest

import hemiface

EXECUTABLE = os.environ["HEMIFACE_EXECUTABLE"]
DEMO = os.environ["HEMIFACE_DEMO_VIDEO"]
SOURCE = os.environ["HEMIFACE_SOURCE_DIR"]
WORK = os.environ["HEMIFACE_TEST_DIR"]
PHOTO = "/usr/share/matplotlib/mpl-data/sample_data/grace_hopper.jpg"


def fresh(name):
    path = os.path.join(WORK, name)
    shutil.rmtree(path, ignore_errors=True)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    return path


def cli(*args):
    return subprocess.run([EXECUTABLE, *args], capture_output=True, text=True)


def cli_error(*args):
    """The CLI's one-line error for ARGS: (exit code, the message after 'hemiface: ')."""
    run = cli(*args)
    lines = run.stderr.strip().splitlines()
    assert run.returncode != 0 and len(lines) == 1 and lines[0].startswith("hemiface: "), run.stderr
    return run.returncode, lines[0][len("hemiface: "):]


def read_frames_csv(path):
    import csv
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return {name: [row[c] for row in body] for c, name in enumerate(header)}


@pytest.fixture(scope="session")
def short_video():
    """One second (25 frames) of the demo's motion."""
    path = os.path.join(WORK, "short.mp4")
    if not os.path.exists(path):
        subprocess.run(["bash", os.path.join(SOURCE, "scripts", "make_demo_video.sh"), path, "", "1"], check=True)
    return path


@pytest.fixture(scope="session")
def photo_png():
    """The packaged photo as PNG (lossless): its pixels as numpy BGR, and a folder the CLI reads
    the very same pixels from."""
    folder = fresh("photo")
    os.makedirs(folder)
    png = os.path.join(folder, "grace_hopper.png")
    subprocess.run(["ffmpeg", "-loglevel", "error", "-y", "-i", PHOTO, png], check=True)
    raw = subprocess.run(["ffmpeg", "-loglevel", "error", "-i", png, "-f", "rawvideo", "-pix_fmt", "bgr24", "-"],
                         check=True, capture_output=True).stdout
    image = np.frombuffer(raw, dtype=np.uint8).reshape(600, 512, 3)
    return folder, image


def test_imported_from_the_expected_place():
    expected = os.environ.get("HEMIFACE_EXPECT_MODULE_DIR")
    if expected:
        assert os.path.realpath(hemiface.__file__).startswith(os.path.realpath(expected)), hemiface.__file__
    assert hemiface.__version__ == cli("--version").stdout.split()[1]


def test_measure_equals_the_cli_to_1e9():
    """The demo video through measure() and through `hemiface measure` with the same options:
    every measure value to 1e-9 (frames.csv holds them exactly), landmarks to frames.csv's 1e-4,
    the same frames tracked and the same statistics."""
    cli_out = fresh("equal/cli")
    run = cli("measure", DEMO, "--out", cli_out, "--measure", "procrustes,movement", "--quiet", "--no-report")
    assert run.returncode == 0, run.stderr
    expected = read_frames_csv(os.path.join(cli_out, "frames.csv"))
    with open(os.path.join(cli_out, "summary.json")) as f:
        expected_summary = json.load(f)

    table, summary = hemiface.measure(DEMO, tracker="dlib", measures=["procrustes", "movement"], as_dataframe=False)
    assert list(table)[:-1] == list(expected), "the table's columns are frames.csv's, then message"
    frames = len(expected["frame"])
    assert frames == 250 and all(len(column) == frames for column in table.values())
    np.testing.assert_array_equal(table["frame"], np.arange(frames))
    np.testing.assert_array_equal(table["success"], np.array(expected["success"]) == "1")
    assert table["success"].sum() > 0.9 * frames
    value_columns = [c for c in expected if c.startswith(("procrustes_", "movement", "pose_"))]
    assert "procrustes_asym" in value_columns and "movement_left" in value_columns
    compared = 0
    for column in value_columns:
        want = np.array([float(v) if v != "" else math.nan for v in expected[column]])
        got = table[column]
        np.testing.assert_array_equal(np.isnan(got), np.isnan(want), err_msg=column)
        finite = ~np.isnan(want)
        np.testing.assert_allclose(got[finite], want[finite], rtol=0, atol=1e-9, err_msg=column)
        compared += int(finite.sum())
    assert compared > 1000
    for i in range(68):
        for axis in "xy":
            column = f"{axis}_{i}"
            want = np.array([float(v) if v != "" else math.nan for v in expected[column]])
            np.testing.assert_allclose(table[column], want, rtol=0, atol=5.1e-5, equal_nan=True, err_msg=column)
    for column, stats in expected_summary["statistics"].items():
        for key, value in stats.items():
            got = summary["statistics"][column][key]
            if isinstance(value, float):
                assert got == pytest.approx(value, abs=1e-9), (column, key)
            else:
                assert got == value, (column, key)
    assert summary["options"] == {**expected_summary["options"], "out": summary["options"]["out"]}


def test_keyword_options_reach_the_cli_options(short_video):
    out = fresh("options")
    _, summary = hemiface.measure(short_video, out=out, pose_correction="none", detect_upsample=1,
                                  procrustes_regions=["eyes", "mouth"], dlib_box_samples=5, detect_threshold=-0.25,
                                  as_dataframe=False)
    options = summary["options"]
    assert options["detect-threshold"] == -0.25, "a negative number is a value, not an option"
    assert options["pose-correction"] == "none" and options["detect-upsample"] == 1
    assert options["dlib-box-samples"] == 5 and options["out"] == out
    assert summary["measures"][0]["settings"]["regions"] == ["eyes", "mouth"]
    assert os.path.exists(os.path.join(out, "frames.csv")), "out= keeps the folder"
    with pytest.raises(hemiface.OutputError, match="already holds results; pass --overwrite"):
        hemiface.measure(short_video, out=out)
    hemiface.measure(short_video, out=out, overwrite=True, as_dataframe=False)


def test_table_is_a_dict_of_numpy_arrays_without_pandas(short_video, monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)  # `import pandas` raises ImportError
    table, summary = hemiface.measure(short_video, measures="procrustes")
    assert isinstance(table, dict) and summary["status"] == "complete"
    assert table["frame"].dtype == np.int64 and table["success"].dtype == np.bool_
    assert table["procrustes_asym"].dtype == np.float64 and len(table["procrustes_asym"]) == 25
    assert table["message"].dtype == object
    with pytest.raises(ImportError):
        hemiface.measure(short_video, as_dataframe=True)


def test_table_is_a_dataframe_with_pandas(short_video):
    pandas = pytest.importorskip("pandas", reason="python3-pandas is not installed")
    table, _ = hemiface.measure(short_video)
    assert isinstance(table, pandas.DataFrame) and len(table) == 25 and "procrustes_asym" in table.columns


@pytest.mark.parametrize("python_call, cli_args", [
    (lambda v, o: hemiface.measure(v, out=o, detect_upsampel=1), ["--detect-upsampel", "1"]),
    (lambda v, o: hemiface.measure(v, out=o, tracker="aan"), ["--tracker", "aan"]),
    (lambda v, o: hemiface.measure(v, out=o, measures=["procrustes", "textur"]), ["--measure", "procrustes,textur"]),
    (lambda v, o: hemiface.measure(v, out=o, detect_upsample=7), ["--detect-upsample", "7"]),
    (lambda v, o: hemiface.measure(v, out=o, aam_fitter="regression"), ["--aam-fitter", "regression"]),
    (lambda v, o: hemiface.measure(v, out=o, model="/no/such/model.dat"), ["--model", "/no/such/model.dat"]),
])
def test_errors_carry_the_cli_message(short_video, python_call, cli_args):
    out = fresh("errors")
    code, message = cli_error("measure", short_video, "--out", out, *cli_args)
    kinds = {2: hemiface.UsageError, 3: hemiface.InputError, 4: hemiface.ModelError, 5: hemiface.OutputError,
             6: hemiface.DataError}
    with pytest.raises(kinds[code]) as caught:
        python_call(short_video, out)
    assert str(caught.value) == message
    assert isinstance(caught.value, hemiface.Error)


def test_unreadable_input_is_an_oserror_with_the_cli_message():
    out = fresh("missing")
    missing = os.path.join(WORK, "no-such-video.mp4")
    code, message = cli_error("measure", missing, "--out", out)
    assert code == 3
    with pytest.raises(OSError) as caught:
        hemiface.measure(missing, out=out)
    assert isinstance(caught.value, hemiface.InputError) and str(caught.value) == message


def test_no_face_in_any_frame_raises_with_the_table(monkeypatch):
    """A grey video: every frame without a face is the CLI's exit code 8, a NoFaceError here."""
    video = os.path.join(WORK, "grey.mp4")
    subprocess.run(["ffmpeg", "-loglevel", "error", "-y", "-f", "lavfi", "-i", "color=c=gray:s=320x240:r=25:d=0.4",
                    "-c:v", "libx264", "-pix_fmt", "yuv420p", video], check=True)
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(hemiface.NoFaceError, match="no face was found in any of the 10 frames") as caught:
        hemiface.measure(video)
    assert not caught.value.table["success"].any() and caught.value.summary["frames"]["success"] == 0
    assert all(m for m in caught.value.table["message"])


@pytest.mark.parametrize("call, error, message", [
    (lambda: hemiface.measure(42), TypeError, "video must be a path"),
    (lambda: hemiface.measure(DEMO, measures=[1]), TypeError, "measures must be a name or a non-empty list"),
    (lambda: hemiface.measure(DEMO, measures=[]), TypeError, "measures must be a name or a non-empty list"),
    (lambda: hemiface.measure(DEMO, tracker=None), TypeError, "tracker must be a name"),
    (lambda: hemiface.measure(DEMO, detect_upsample={"a": 1}), TypeError, "option --detect-upsample: expected a number"),
    (lambda: hemiface.measure(DEMO, resume=True), TypeError, "'resume' is not an option here"),
    (lambda: hemiface.measure(DEMO, as_dataframe="yes"), TypeError, "as_dataframe must be None, True or False"),
    (lambda: hemiface.Tracker(3), TypeError, "tracker name must be a str"),
    (lambda: hemiface.Tracker("dlib", aam_fitter="regression"), hemiface.UsageError,
     "--aam-fitter applies to tracker 'aam', not 'dlib'"),
    (lambda: hemiface.Tracker("dlib", procrustes_regions="eyes"), hemiface.UsageError,
     "--procrustes-regions applies to measure 'procrustes', which is not selected"),
    (lambda: hemiface.Tracker("dlib", model="/no/such/model.dat"), hemiface.ModelError, "/no/such/model.dat"),
])
def test_bad_arguments_are_clear_exceptions(call, error, message, tmp_path, monkeypatch):
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    with pytest.raises(error) as caught:
        call()
    assert message in str(caught.value)
    assert os.listdir(tmp_path) == [], "a refused call leaves no temporary folder"


def test_tracker_on_a_numpy_image_equals_the_cli(photo_png):
    """The photo tracked from numpy has the CLI's landmarks (frames.csv's 1e-4), and
    procrustes_asymmetry of them is the CLI's procrustes measure (image plane) to 1e-9."""
    folder, image = photo_png
    out = fresh("photo_cli")
    run = cli("measure", folder, "--stills", "--pose-correction", "none", "--out", out, "--quiet", "--no-report")
    assert run.returncode == 0, run.stderr
    expected = read_frames_csv(os.path.join(out, "frames.csv"))
    assert expected["success"] == ["1"]

    tracker = hemiface.Tracker("dlib")
    assert tracker.scheme == "ibug68" and tracker.describe()["model_sha256"]
    landmarks = tracker.track(image)
    assert landmarks.shape == (68, 2) and landmarks.dtype == np.float64
    assert tracker.message == "" and 0 < tracker.confidence <= 1
    want = np.array([[float(expected[f"x_{i}"][0]), float(expected[f"y_{i}"][0])] for i in range(68)])
    np.testing.assert_allclose(landmarks, want, rtol=0, atol=5.1e-5)
    # The subject's right eye (36-41) appears on the image's left.
    assert landmarks[36:42, 0].mean() < landmarks[42:48, 0].mean()

    values = hemiface.procrustes_asymmetry(landmarks)
    for column, value in values.items():
        assert value == pytest.approx(float(expected[column][0]), abs=1e-9), column
    assert 0 < values["procrustes_asym"] < 0.1

    # Grey, Fortran-ordered and read-only images are fine; the same photo gives the same face.
    grey = np.ascontiguousarray(image.mean(axis=2).astype(np.uint8))
    assert hemiface.Tracker("dlib").track(grey) is not None
    fortran = np.asfortranarray(image)
    fortran.flags.writeable = False
    assert not fortran.flags.c_contiguous
    np.testing.assert_allclose(hemiface.Tracker("dlib").track(fortran), landmarks, atol=1e-9)


def test_tracker_without_a_face_returns_none_and_says_why():
    tracker = hemiface.Tracker("dlib")
    assert tracker.track(np.full((240, 320, 3), 128, dtype=np.uint8)) is None
    assert "no face" in tracker.message and tracker.confidence == 0


@pytest.mark.parametrize("image, error, message", [
    ([[0, 0], [0, 0]], TypeError, "image must be a numpy array"),
    (np.zeros((10, 10, 3), dtype=np.float32), TypeError, "image must be uint8"),
    (np.zeros((10, 10, 4), dtype=np.uint8), ValueError, "image must be H x W x 3 (BGR) or H x W (grey)"),
    (np.zeros((0, 10, 3), dtype=np.uint8), ValueError, "image is empty"),
])
def test_tracker_refuses_bad_images(image, error, message):
    with pytest.raises(error, match=message.replace("(", r"\(").replace(")", r"\)")):
        hemiface.Tracker("dlib").track(image)


def test_procrustes_asymmetry_is_invariant_to_a_similarity_and_refuses_bad_points(photo_png):
    _, image = photo_png
    landmarks = hemiface.Tracker("dlib").track(image)
    base = hemiface.procrustes_asymmetry(landmarks)
    angle, scale = 0.3, 1.7
    rotation = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
    moved = scale * landmarks @ rotation.T + np.array([40.0, -25.0])
    values = hemiface.procrustes_asymmetry(moved)
    assert values["procrustes_asym"] == pytest.approx(base["procrustes_asym"], abs=1e-9)
    assert values["procrustes_asym_px"] == pytest.approx(scale * base["procrustes_asym_px"], abs=1e-9)
    eyes = hemiface.procrustes_asymmetry(landmarks, regions=["eyes"])
    assert "procrustes_asym_eyes" in eyes and "procrustes_asym_mouth" not in eyes
    assert eyes["procrustes_asym"] != base["procrustes_asym"]

    with pytest.raises(ValueError, match=r"landmarks must be 68 x 2 .* got shape \(5, 2\)"):
        hemiface.procrustes_asymmetry(np.zeros((5, 2)))
    nan = landmarks.copy()
    nan[10, 1] = math.nan
    with pytest.raises(ValueError, match="landmark 10 is not finite"):
        hemiface.procrustes_asymmetry(nan)
    with pytest.raises(TypeError, match="landmarks must be numbers"):
        hemiface.procrustes_asymmetry(np.array([["a", "b"]] * 68))
    with pytest.raises(hemiface.UsageError, match="eyez"):
        hemiface.procrustes_asymmetry(landmarks, regions=["eyez"])
    with pytest.raises(hemiface.DataError, match="no procrustes asymmetry for these landmarks"):
        hemiface.procrustes_asymmetry(np.zeros((68, 2)))
    with pytest.raises(TypeError, match="points must be point indices"):
        hemiface.procrustes_asymmetry(landmarks, points=[1.5])


def test_measure_releases_the_gil():
    """Another Python thread runs while measure() tracks the demo (a second or more): with the
    GIL held it could tick only in the few milliseconds before and after the C++ call."""
    state = {"inside": False, "ticks": 0}

    def run():
        state["inside"] = True
        hemiface.measure(DEMO, as_dataframe=False)
        state["inside"] = False

    thread = threading.Thread(target=run)
    thread.start()
    while thread.is_alive():
        if state["inside"]:
            state["ticks"] += 1
        time.sleep(0.001)
    thread.join()
    assert state["ticks"] > 100, state


def test_ctrl_c_stops_the_run_and_raises_keyboardinterrupt(tmp_path):
    """SIGINT during measure(): the run stops after the frame at hand (not killed) and Python
    raises KeyboardInterrupt; the folder says interrupted, as the CLI's would."""
    out = str(tmp_path / "interrupted")
    # Detecting on every frame makes the demo take seconds (tracking it takes one).
    script = ("import hemiface, sys\n"
              "try:\n"
              f"    hemiface.measure({DEMO!r}, out={out!r}, detect_every_frame=True, as_dataframe=False)\n"
              "except KeyboardInterrupt:\n"
              "    sys.exit(42)\n")
    process = subprocess.Popen([sys.executable, "-c", script], stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 60
    while time.time() < deadline and not os.path.exists(os.path.join(out, "frames.csv")):
        time.sleep(0.05)
    time.sleep(0.5)
    process.send_signal(2)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 42, stderr
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    assert summary["status"] == "interrupted" and 0 < summary["frames"]["total"] < 250, summary["frames"]
