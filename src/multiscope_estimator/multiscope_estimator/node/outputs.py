"""The estimator's custom output messages, built from the core's results (numpy in, messages out).

One place where a poke, an estimate or a ranking becomes ``multiscope_msgs``: the node publishes what these return
and nothing else touches the message fields. Every stamp is the measurement's (the poke's end); frames as the
message definitions document them (the arms' EE frames; ``NextPoke.probe_lead`` in the probe arm's).
"""

from __future__ import annotations

import numpy as np
from geometry_msgs.msg import PoseWithCovarianceStamped, Vector3
from numpy.typing import NDArray

from multiscope_estimator.core.filter.results import ObjectEstimate
from multiscope_estimator.core.policy.ranked import Ranking
from multiscope_estimator.core.sensing.poke_detector import DetectedPoke
from multiscope_estimator.node.boundary import pose_covariance, se2_pose, to_time
from multiscope_estimator.node.visual import point_list, vector_list
from multiscope_msgs.msg import ContactParticles, NextPoke, Particle, ParticleCloud, PokeEvent

Array = NDArray[np.float64]


def poke_event(poke: DetectedPoke, index: int, frames: tuple[str, str]) -> PokeEvent:
    """The detected poke ``index`` (0-based): its window, both wrenches in the drivers' (libfranka) sign, Sigma_m."""
    ev = PokeEvent()
    ev.header.stamp = to_time(poke.end_ns)
    ev.index = index
    ev.start, ev.end = to_time(poke.start_ns), to_time(poke.end_ns)
    ev.tool_frame_id, ev.probe_frame_id = frames
    franka = -poke.poke.wrench_ee  # the core holds the environment's wrench on the object
    for wmsg, w in ((ev.tool_wrench, franka[0]), (ev.probe_wrench, franka[1])):
        wmsg.force.x, wmsg.force.y, wmsg.force.z = (float(v) for v in w[:3])
        wmsg.torque.x, wmsg.torque.y, wmsg.torque.z = (float(v) for v in w[3:])
    ev.tool_wrench_covariance = [float(v) for v in poke.poke.wrench_cov[0].reshape(36)]
    ev.probe_wrench_covariance = [float(v) for v in poke.poke.wrench_cov[1].reshape(36)]
    return ev


def estimate_pose(est: ObjectEstimate, stamp: object, frame: str) -> PoseWithCovarianceStamped:
    """The object's mean in-hand pose with its covariance, in its arm's EE frame ``frame``."""
    pwc = PoseWithCovarianceStamped()
    pwc.header.stamp, pwc.header.frame_id = stamp, frame
    se2_pose(pwc.pose.pose, est.mean)
    pwc.pose.covariance = pose_covariance(est.covariance)
    return pwc


def particle_cloud(est: ObjectEstimate, stamp: object, frame: str, obj: str) -> ParticleCloud:
    """The object's pose particles with their weights, in ``frame``."""
    cloud = ParticleCloud()
    cloud.header.stamp, cloud.header.frame_id, cloud.object_id = stamp, frame, obj
    for pose, w in zip(est.poses, est.weights, strict=True):
        p = Particle()
        se2_pose(p.pose, pose)
        p.weight = float(w)
        cloud.particles.append(p)
    return cloud


def contact_particles(est: ObjectEstimate, stamp: object, frame: str, obj: str) -> ContactParticles:
    """The object's contact particles: points (m), forces (N) and weights, in ``frame``."""
    contacts = ContactParticles()
    contacts.header.stamp, contacts.header.frame_id, contacts.object_id = stamp, frame, obj
    contacts.points = point_list(est.contacts.points_ee)
    contacts.forces = vector_list(est.contacts.forces_ee)
    contacts.weights = [float(w) for w in est.contacts.weights]
    return contacts


def next_poke(ranking: Ranking, stamp_ns: int, frame: str, lead: Array | None, stop: tuple[bool, str]) -> NextPoke:
    """The best of ``ranking`` (tool arm's EE frame ``frame``) and the whole ranking; the probe's lead, the stop.

    An empty ranking leaves the best line's fields at zero; ``lead`` None leaves ``probe_lead`` zero (the tip's end).
    """
    msg = NextPoke()
    msg.header.stamp, msg.header.frame_id = to_time(stamp_ns), frame
    points, approaches = point_list(ranking.points_ee), vector_list(ranking.approaches_ee)
    if points:
        msg.point, msg.approach = points[0], approaches[0]
        msg.expected_information = float(ranking.information[0])
        msg.hit_fraction = float(ranking.hit_fraction[0])
    if lead is not None:
        msg.probe_lead = Vector3(x=float(lead[0]), y=float(lead[1]), z=float(lead[2]))
    msg.stop, msg.stop_reason = stop
    msg.ranked_points, msg.ranked_approaches = points, approaches
    msg.ranked_information = [float(v) for v in ranking.information]
    return msg
