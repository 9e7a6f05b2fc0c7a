"""Plans in processes forked after a plan (a multiprocessing pool with Linux's default start
method): the threads of the parent's plan do not exist in the children, and a child's plan
must not wait for them."""
import multiprocessing

import amflat
from conftest import SOURCE_DIR

K0 = str(SOURCE_DIR / "scenes" / "quad_k0.yaml")


def plan_duration(path):
    plan = amflat.plan(amflat.load_scene(path), track=False)
    return plan.feasible, plan.duration


def test_a_forked_pool_plans_after_the_parent_planned():
    parent = plan_duration(K0)  # the parent's threads exist from here on
    assert parent[0]
    with multiprocessing.get_context("fork").Pool(2) as pool:
        # A child that waited for the parent's threads would never answer.
        children = pool.map_async(plan_duration, [K0, K0]).get(timeout=120)
    assert children == [parent, parent]  # the same plan, to the bit
