"""Ctrl-C stops a long segmentation with KeyboardInterrupt, and segment releases the GIL while it runs."""
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np

import smsm

# A segmentation that would run for minutes: convergence never reached (tolerance 0), a high iteration cap. It says
# "segmenting" from its first progress report, so the signal comes while segment runs, whatever the machine's speed.
CHILD = textwrap.dedent("""
    import sys
    import nibabel, smsm
    model = smsm.Model.load(sys.argv[1])
    image = nibabel.load(sys.argv[2])
    calls = []
    def progress(fraction):
        if not calls:
            print("segmenting", flush=True)
        calls.append(fraction)
    try:
        smsm.segment(model, image, iterations=10000000, convergence_tolerance=0.0, progress=progress)
        print("finished", flush=True)
    except KeyboardInterrupt:
        print(f"KeyboardInterrupt at {calls[-1]:.6f}", flush=True)
""")


def test_ctrl_c_stops_a_long_segmentation(data):
    child = subprocess.Popen([sys.executable, "-c", CHILD, str(data / "model.vtp"),
                              str(data / "patient" / "image.nii.gz")],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=os.environ.copy())
    try:
        assert child.stdout.readline().strip() == "segmenting"
        child.send_signal(signal.SIGINT)
        out, err = child.communicate(timeout=120)  # a guard against a hang, not a measure of speed
    finally:
        if child.poll() is None:
            child.kill()
    assert child.returncode == 0, err
    words = out.split()
    assert words[0] == "KeyboardInterrupt", (out, err)
    # Stopped long before the end of its 10^7 iterations.
    assert float(words[2]) < 0.5, out


def test_segment_releases_the_gil(model, patient):
    done = threading.Event()

    def run():
        smsm.segment(model, patient, iterations=3000, convergence_tolerance=0.0)
        done.set()

    worker = threading.Thread(target=run)
    start = time.monotonic()
    worker.start()
    ticks = 0
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    worker.join()
    elapsed = time.monotonic() - start
    # While the segmentation ran, this thread kept running Python code: the GIL was free.
    assert elapsed > 0.2
    assert ticks > 50, (ticks, elapsed)


def test_concurrent_calls_with_threads_and_progress(model, patient):
    # Two Python threads segment at once, each with a thread count (a process-wide ITK setting taken in turn) and
    # a progress callable (which needs the GIL while the other call may wait for its turn).
    expected = np.asarray(smsm.segment(model, patient).segmentation.dataobj)
    results, errors = [], []

    def run(threads):
        try:
            calls = []
            result = smsm.segment(model, patient, threads=threads, progress=calls.append)
            results.append((np.asarray(result.segmentation.dataobj), len(calls)))
        except Exception as error:  # reported below
            errors.append(error)

    workers = [threading.Thread(target=run, args=(n,)) for n in (1, 2)]
    for worker in workers:
        worker.start()
    for worker in workers:
        worker.join(timeout=120)
    assert not any(worker.is_alive() for worker in workers), "deadlock"
    assert not errors, errors
    assert len(results) == 2
    for segmentation, calls in results:
        assert np.array_equal(segmentation, expected) and calls > 10


READ_CHILD = textwrap.dedent("""
    import gzip, struct, sys
    import smsm
    # A 448^3 .nii.gz of zeros: a few MB on disk, seconds to read.
    header = bytearray(352)
    header[0:4] = (348).to_bytes(4, "little")
    for i, v in enumerate([3, 448, 448, 448, 1, 1, 1, 1]):
        header[40 + 2 * i:42 + 2 * i] = v.to_bytes(2, "little")
    header[70:72] = (16).to_bytes(2, "little")
    header[72:74] = (32).to_bytes(2, "little")
    header[76:108] = struct.pack("<8f", 1, 1, 1, 1, 1, 1, 1, 1)
    header[108:112] = struct.pack("<f", 352.0)
    header[112:116] = struct.pack("<f", 1.0)
    header[344:348] = b"n+1\\0"
    with gzip.open(sys.argv[1], "wb", compresslevel=1) as out:
        out.write(bytes(header))
        plane = bytes(448 * 448 * 4)
        for _ in range(448):
            out.write(plane)
    try:
        smsm.read_image(sys.argv[1])
        print("finished", flush=True)
    except KeyboardInterrupt:
        print("KeyboardInterrupt", flush=True)
""")


def readers_of(path):
    """The process ids of the image reading programs (smsm-image-reader) that read `path`."""
    found = []
    for entry in os.listdir("/proc"):
        try:
            with open(f"/proc/{entry}/cmdline", "rb") as f:
                cmdline = f.read()
        except OSError:
            continue
        if b"smsm-image-reader" in cmdline and str(path).encode() in cmdline:
            found.append(int(entry))
    return found


def test_ctrl_c_stops_an_image_read(tmp_path):
    """Ctrl-C during smsm.read_image raises KeyboardInterrupt inside the read and kills the reading program. The
    reading program is stopped (SIGSTOP) before the signal, so the read cannot end by itself: only the interrupt
    ends it, whatever the machine's speed."""
    path = tmp_path / "slow.nii.gz"
    child = subprocess.Popen([sys.executable, "-c", READ_CHILD, str(path)], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True, env=os.environ.copy())
    try:
        readers = []
        while not readers and child.poll() is None:
            readers = readers_of(path)
            time.sleep(0.01)  # waits for the reading program to start
        assert readers, child.communicate()
        for reader in readers:
            os.kill(reader, signal.SIGSTOP)
        child.send_signal(signal.SIGINT)
        out, err = child.communicate(timeout=120)  # a guard against a hang, not a measure of speed
    finally:
        if child.poll() is None:
            child.kill()
    assert child.returncode == 0, err
    assert out.strip() == "KeyboardInterrupt", (out, err)
    assert not readers_of(path), "the reading program outlived the interrupted read"
