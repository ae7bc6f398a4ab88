"""(c) A sketch of a ROS 2 node wrapping tava.Session. UNTESTED: ROS 2 (rclpy) is not packaged in Debian
bookworm, so nothing here runs in tava's tests; it shows where the three calls go.

Topics (std_msgs, JSON in String messages, to keep the sketch free of custom message packages):
  in  /tava/scan      {"after_scan": 0.82}                            -> publishes /tava/recommendation
  in  /tava/outcome   {"action": 1, "threat": 1, "trust_report": 0.74} -> publishes /tava/record
Parameters: study (exp2), strategy (adaptive-learner), initial_trust (0.7), sites (40).

    PYTHONPATH=build/python ros2 run ... (or: python3 rclpy_node.py with a sourced ROS 2)
"""
import json

import rclpy
from rclpy.node import Node
from std_msgs.msg import String

import tava


class TavaAgentNode(Node):
    def __init__(self):
        super().__init__("tava_agent")
        study = self.declare_parameter("study", "exp2").value
        strategy = self.declare_parameter("strategy", "adaptive-learner").value
        initial_trust = self.declare_parameter("initial_trust", 0.7).value
        sites = self.declare_parameter("sites", 40).value
        self.session = tava.Session(study, strategy, initial_trust=initial_trust, sites=sites)
        self.recommendation = self.create_publisher(String, "/tava/recommendation", 10)
        self.record = self.create_publisher(String, "/tava/record", 10)
        self.create_subscription(String, "/tava/scan", self.on_scan, 10)
        self.create_subscription(String, "/tava/outcome", self.on_outcome, 10)

    def on_scan(self, msg):
        try:
            prompt = self.session.prompt(json.loads(msg.data)["after_scan"])
        except (ValueError, KeyError, tava.StateError) as e:  # bad input or a call out of turn
            self.get_logger().error(f"scan: {e}")
            return
        self.recommendation.publish(String(data=json.dumps(prompt.to_dict())))

    def on_outcome(self, msg):
        try:
            m = json.loads(msg.data)
            record = self.session.submit(m["action"], m["threat"], m["trust_report"])
        except (ValueError, KeyError, tava.StateError) as e:
            self.get_logger().error(f"outcome: {e}")
            return
        self.record.publish(String(data=json.dumps(record.to_dict())))
        if self.session.finished:
            self.get_logger().info("mission finished")


def main():
    rclpy.init()
    node = TavaAgentNode()
    try:
        rclpy.spin(node)
    finally:
        node.destroy_node()
        rclpy.shutdown()


if __name__ == "__main__":
    main()
