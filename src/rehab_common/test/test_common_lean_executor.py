"""LeanExecutor serves everything SingleThreadedExecutor serves: subscriptions (direct, with
message info, coroutine), timers, services and clients; and stops when the context shuts down."""
import threading
import time

import pytest
import rclpy
from rclpy.context import Context
from rclpy.node import Node
from rclpy.qos import QoSProfile
from std_msgs.msg import Int32
from std_srvs.srv import Trigger

from rehab_common.ros.lean_executor import LeanExecutor
from rehab_common.testing.ros_graph import isolated_domain


@pytest.fixture
def context(monkeypatch):
    monkeypatch.setenv('ROS_DOMAIN_ID', isolated_domain())
    ctx = Context()
    rclpy.init(context=ctx)
    yield ctx
    rclpy.try_shutdown(context=ctx)


def spin_until(executor, condition, timeout_s=10.0):
    end = time.monotonic() + timeout_s
    while not condition() and time.monotonic() < end:
        executor.spin_once_lean()
    return condition()


def test_serves_subscriptions_timers_services_and_clients(context):
    node = Node('lean_test', context=context)
    executor = LeanExecutor(context=context)
    executor.add_node(node)
    got, with_info, in_coroutine, ticks = [], [], [], []
    qos = QoSProfile(depth=100)
    node.create_subscription(Int32, 'numbers', lambda m: got.append(m.data), qos)
    node.create_subscription(Int32, 'numbers', lambda m, info: with_info.append(info), qos)

    async def coroutine_callback(msg):
        in_coroutine.append(msg.data)
    node.create_subscription(Int32, 'numbers', coroutine_callback, qos)
    node.create_timer(0.01, lambda: ticks.append(1))
    node.create_service(Trigger, 'ping', lambda _req, res: setattr(res, 'success', True) or res)
    client = node.create_client(Trigger, 'ping')
    pub = node.create_publisher(Int32, 'numbers', qos)
    assert spin_until(executor, lambda: pub.get_subscription_count() == 3 and client.service_is_ready())
    for k in range(50):
        pub.publish(Int32(data=k))
    future = client.call_async(Trigger.Request())
    assert spin_until(executor, lambda: len(got) == 50 and len(in_coroutine) == 50 and future.done()
                      and len(ticks) >= 3)
    assert got == list(range(50)) and in_coroutine == list(range(50))
    assert len(with_info) == 50 and all(i['source_timestamp'] > 0 for i in with_info)
    assert future.result().success
    node.destroy_node()


def test_spin_returns_when_the_context_shuts_down(context):
    node = Node('lean_stop', context=context)
    executor = LeanExecutor(context=context)
    executor.add_node(node)
    errors = []

    def run():
        try:
            executor.spin()
        except rclpy.executors.ExternalShutdownException:
            pass
        except Exception as err:  # pragma: no cover - reported below
            errors.append(err)
    thread = threading.Thread(target=run)
    thread.start()
    time.sleep(0.2)
    rclpy.shutdown(context=context)
    thread.join(5.0)
    assert not thread.is_alive() and not errors
