"""The one entry-point shape every rehab executable uses."""
from __future__ import annotations

import os
import sys
from typing import Callable, List, Optional

import rclpy
import rclpy.executors
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node


def spin(node_factory: Callable[[], Node], args: Optional[List[str]] = None) -> int:
    """rclpy.init, build the node, spin until Ctrl-C or shutdown, tear down; return an exit code.

    A node that refuses its start-up parameters (ValueError, or rclpy's own parameter
    exceptions) exits with code 2 and one line saying why.
    """
    rclpy.init(args=args)
    node = None
    code = 0
    try:
        node = node_factory()
        executor = make_executor()
        executor.add_node(node)
        _spin_maybe_profiled(executor, node.get_name())
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (ValueError, rclpy.exceptions.InvalidParameterValueException,
            rclpy.exceptions.ParameterException) as err:
        if node is not None and not rclpy.ok():
            pass  # a callback cut short by a SIGINT/SIGTERM shutdown, not a refused start-up
        else:
            print(f'error: {err}', file=sys.stderr)
            code = 2
    except Exception:  # noqa: BLE001 - the same race with any other error type
        if rclpy.ok():
            raise
    finally:
        if node is not None:
            close = getattr(node, 'close', None)
            if close:
                close()
            node.destroy_node()
        rclpy.try_shutdown()
    return code


def _spin_maybe_profiled(executor, name: str) -> None:
    """executor.spin(); with REHAB_PROFILE_DIR set, under cProfile, stats in DIR/<node>.prof."""
    out_dir = os.environ.get('REHAB_PROFILE_DIR')
    if not out_dir:
        executor.spin()
        return
    import cProfile
    profiler = cProfile.Profile()
    try:
        profiler.runcall(executor.spin)
    finally:
        os.makedirs(out_dir, exist_ok=True)
        profiler.dump_stats(os.path.join(out_dir, f'{name}.prof'))


def make_executor():
    """LeanExecutor (rehab_common.ros.lean_executor); REHAB_EXECUTOR=single picks rclpy's
    SingleThreadedExecutor, REHAB_EXECUTOR=events its experimental EventsExecutor.

    Lean is the default because rclpy's own dispatch costs ~0.2 ms of Python per callback here,
    more than any of our cores (docs/benchmarks.md). The EventsExecutor is not: in the Kilted
    wheels (rclpy 9.1.2) it busy-spins a core per node and dropped service responses, and
    Jazzy's rclpy may not have it.
    """
    choice = os.environ.get('REHAB_EXECUTOR', 'lean')
    if choice == 'events':
        try:
            from rclpy.experimental import EventsExecutor
            return EventsExecutor()
        except ImportError:
            pass
    if choice == 'single':
        return rclpy.executors.SingleThreadedExecutor()
    from rehab_common.ros.lean_executor import LeanExecutor
    return LeanExecutor()
