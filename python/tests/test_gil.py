"""The long calls release the GIL: a Python thread keeps counting while they run."""
import threading
import time

import numpy as np

import amflat


def count_during(call):
    """How often a Python thread ticked (every ~1 ms) while call() ran in the main thread."""
    ticks, stop = [0], threading.Event()

    def counter():
        while not stop.is_set():
            ticks[0] += 1
            time.sleep(0.001)

    thread = threading.Thread(target=counter)
    thread.start()
    time.sleep(0.05)  # the thread is running
    before = ticks[0]
    start = time.perf_counter()
    result = call()
    elapsed = time.perf_counter() - start
    during = ticks[0] - before
    stop.set()
    thread.join()
    return result, during, elapsed


def test_plan_releases_the_gil(scene):
    # Three plans back to back: a window of ~0.4 s, long enough on a busy machine.
    result, during, elapsed = count_during(lambda: [amflat.plan(scene, track=False) for _ in range(3)])
    assert all(r.feasible for r in result)
    # Holding the GIL, the thread could not tick at all during the call; 2 cores shared with
    # other work still give it a fair share of ~1 ms ticks.
    assert elapsed > 0.05
    assert during >= 10, f"{during} ticks in {elapsed:.3f} s"


def test_track_releases_the_gil(scene, py_plan):
    result, during, elapsed = count_during(lambda: amflat.track(scene, py_plan))
    assert result.feasible
    assert during >= 10, f"{during} ticks in {elapsed:.3f} s"


def test_plans_in_threads_run_one_at_a_time(scene, py_plan):
    # Each plan in its own thread: serialized inside, and each the same as planned alone.
    results = [None, None]

    def plan(i):
        results[i] = amflat.plan(scene, track=False)

    threads = [threading.Thread(target=plan, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for r in results:
        assert r.duration == py_plan.duration
        assert all(np.array_equal(r.trajectory[k], v) for k, v in py_plan.trajectory.items())
