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

# A segmentation that would run for minutes: convergence never reached (tolerance 0), a high iteration cap.
CHILD = textwrap.dedent("""
    import sys, time
    import nibabel, smsm
    model = smsm.Model.load(sys.argv[1])
    image = nibabel.load(sys.argv[2])
    print("segmenting", flush=True)
    start = time.monotonic()
    try:
        smsm.segment(model, image, iterations=10000000, convergence_tolerance=0.0)
        print("finished", flush=True)
    except KeyboardInterrupt:
        print(f"KeyboardInterrupt after {time.monotonic() - start:.2f} s", flush=True)
""")


def test_ctrl_c_stops_a_long_segmentation(data):
    child = subprocess.Popen([sys.executable, "-c", CHILD, str(data / "model.vtp"),
                              str(data / "patient" / "image.nii.gz")],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=os.environ.copy())
    try:
        assert child.stdout.readline().strip() == "segmenting"
        time.sleep(1.5)  # well inside the adaptation (about 10^7 iterations at well under a millisecond each)
        sent = time.monotonic()
        child.send_signal(signal.SIGINT)
        out, err = child.communicate(timeout=60)
        stopped = time.monotonic() - sent
    finally:
        if child.poll() is None:
            child.kill()
    assert child.returncode == 0, err
    assert out.startswith("KeyboardInterrupt after"), (out, err)
    assert stopped < 5.0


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
    import gzip, sys
    import smsm
    # A 448^3 .nii.gz of zeros: a few MB on disk, seconds to read.
    header = bytearray(352)
    header[0:4] = (348).to_bytes(4, "little")
    for i, v in enumerate([3, 448, 448, 448, 1, 1, 1, 1]):
        header[40 + 2 * i:42 + 2 * i] = v.to_bytes(2, "little")
    header[70:72] = (16).to_bytes(2, "little")
    header[72:74] = (32).to_bytes(2, "little")
    import struct
    header[76:108] = struct.pack("<8f", 1, 1, 1, 1, 1, 1, 1, 1)
    header[108:112] = struct.pack("<f", 352.0)
    header[112:116] = struct.pack("<f", 1.0)
    header[344:348] = b"n+1\\0"
    with gzip.open(sys.argv[1], "wb", compresslevel=1) as out:
        out.write(bytes(header))
        plane = bytes(448 * 448 * 4)
        for _ in range(448):
            out.write(plane)
    import time
    start = time.monotonic()
    smsm.read_image(sys.argv[1])
    whole = time.monotonic() - start
    print("reading", flush=True)
    start = time.monotonic()
    try:
        smsm.read_image(sys.argv[1])
        print("finished", flush=True)
    except KeyboardInterrupt:
        print(f"KeyboardInterrupt {time.monotonic() - start:.3f} {whole:.3f}", flush=True)
""")


def test_ctrl_c_stops_an_image_read(tmp_path):
    """Ctrl-C during smsm.read_image raises KeyboardInterrupt inside the read (the reading program is killed)."""
    path = tmp_path / "slow.nii.gz"
    child = subprocess.Popen([sys.executable, "-c", READ_CHILD, str(path)], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True, env=os.environ.copy())
    try:
        assert child.stdout.readline().strip() == "reading"
        time.sleep(0.2)
        child.send_signal(signal.SIGINT)
        out, err = child.communicate(timeout=60)
    finally:
        if child.poll() is None:
            child.kill()
    assert child.returncode == 0, err
    words = out.split()
    assert words[0] == "KeyboardInterrupt", (out, err)
    # Raised inside the read, not after a whole read returned.
    assert float(words[1]) < 0.6 * float(words[2]), out
