"""The one entry-point shape every rehab executable uses."""
from __future__ import annotations

import sys
from typing import Callable, List, Optional

import rclpy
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
        rclpy.spin(node)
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
