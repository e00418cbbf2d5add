"""The shared/exclusive lock that lets episode threads share one GPU."""

import threading
import time

from mppi_torch.sim.cuda_sections import SharedExclusiveLock


def test_shared_sections_overlap_and_exclusive_ones_run_alone():
    lock = SharedExclusiveLock()
    inside = {"shared": 0, "exclusive": 0}
    peak = {"shared": 0, "overlap_with_exclusive": 0}
    guard = threading.Lock()

    def enter(kind):
        with guard:
            inside[kind] += 1
            peak["shared"] = max(peak["shared"], inside["shared"])
            if inside["exclusive"] and (inside["shared"] or inside["exclusive"] > 1):
                peak["overlap_with_exclusive"] += 1

    def leave(kind):
        with guard:
            inside[kind] -= 1

    def worker(i):
        for step in range(20):
            section = lock.exclusive() if step % 7 == i % 3 else lock.shared()
            kind = "exclusive" if step % 7 == i % 3 else "shared"
            with section:
                enter(kind)
                time.sleep(0.001)
                leave(kind)

    threads = [threading.Thread(target=worker, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=30)
    assert not any(t.is_alive() for t in threads), "deadlock"
    assert peak["shared"] > 1  # shared sections did run side by side
    assert peak["overlap_with_exclusive"] == 0


def test_exclusive_is_reentrant_and_may_nest_shared():
    lock = SharedExclusiveLock()
    entered = {"nested": False, "other_thread": False}

    def nest():
        with lock.exclusive():
            with lock.exclusive():
                with lock.shared():
                    entered["nested"] = True

    def other():  # once released, a second thread gets an exclusive section
        with lock.exclusive():
            entered["other_thread"] = True

    for target in (nest, other):
        # in a thread with a time-out, so a deadlock fails the test instead of hanging it
        thread = threading.Thread(target=target, daemon=True)
        thread.start()
        thread.join(timeout=10)
        assert not thread.is_alive(), f"{target.__name__}: deadlock"
    assert entered == {"nested": True, "other_thread": True}
