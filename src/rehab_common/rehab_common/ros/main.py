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
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (ValueError, rclpy.exceptions.InvalidParameterValueException,
            rclpy.exceptions.ParameterException) as err:
        print(f'error: {err}', file=sys.stderr)
        code = 2
    finally:
        if node is not None:
            close = getattr(node, 'close', None)
            if close:
                close()
            node.destroy_node()
        rclpy.try_shutdown()
    return code


def make_executor():
    """SingleThreadedExecutor; REHAB_EXECUTOR=events picks rclpy's experimental EventsExecutor.

    Not the default: in the Kilted wheels (rclpy 9.1.2) it busy-spins a core per node and
    dropped service responses here, and Jazzy's rclpy may not have it.
    """
    if os.environ.get('REHAB_EXECUTOR', 'single') == 'events':
        try:
            from rclpy.experimental import EventsExecutor
            return EventsExecutor()
        except ImportError:
            pass
    return rclpy.executors.SingleThreadedExecutor()
