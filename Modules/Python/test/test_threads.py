"""Python threads: generate, segment (file paths, read by the image reading program), save and load from 8
threads at once give the results of one thread, with no deadlock and no spurious error."""
import threading

import nibabel
import numpy as np

import smsm

THREADS = 8
ROUNDS = 3  # 8 threads x 4 calls x 3 rounds: 96 calls (about 10 s); the 50 runs took minutes


def run_in_threads(work, count=THREADS, timeout=120):
    """Runs work(i) in `count` threads at once; returns the results, re-raising the first error. A thread that
    is still running after `timeout` seconds is a deadlock and fails the test."""
    results = [None] * count
    errors = []
    start = threading.Barrier(count)

    def body(i):
        try:
            start.wait()
            results[i] = work(i)
        except BaseException as error:  # noqa: B902 - reported below
            errors.append(error)

    threads = [threading.Thread(target=body, args=(i,), daemon=True) for i in range(count)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout)
    assert not any(t.is_alive() for t in threads), "deadlock: threads still running"
    if errors:
        raise errors[0]
    return results


def test_threads_generate_segment_save_and_load(tmp_path):
    sample = smsm.phantom(size=32, spacing=4.0)
    patient = smsm.phantom(size=32, spacing=4.0, seed=3, translate=(4.0, 0.0, 0.0))
    seg_path = tmp_path / "segmentation.nii.gz"
    image_path = tmp_path / "image.nii.gz"
    patient_path = tmp_path / "patient.nii.gz"
    nibabel.save(sample.segmentation, seg_path)
    nibabel.save(sample.image, image_path)
    nibabel.save(patient.image, patient_path)
    reference = smsm.generate(seg_path, image_path, threads=1)
    reference.save(tmp_path / "reference.vtp")
    expected = np.asarray(smsm.segment(reference, patient_path, threads=1).segmentation.dataobj)
    for round_ in range(ROUNDS):
        def work(i):
            model = smsm.generate(seg_path, image_path)  # both images read from their files
            path = tmp_path / f"model-{round_}-{i}.vtp"
            model.save(path)
            loaded = smsm.Model.load(path)
            result = smsm.segment(loaded, patient_path)
            return model, loaded, np.asarray(result.segmentation.dataobj)

        for model, loaded, segmentation in run_in_threads(work):
            np.testing.assert_array_equal(model.masses, reference.masses)
            np.testing.assert_array_equal(loaded.masses, reference.masses)
            np.testing.assert_array_equal(segmentation, expected)
