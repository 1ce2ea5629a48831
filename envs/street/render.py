"""Frames of ``pharos-street-v0``: highway-env's viewer on the street's drawn lanes, plus its signs.

Vehicles live on the street's one lane (x = distance along it); for drawing each is placed at its
world pose on the drawn ``StraightLane``/``CircularLane`` pieces (``Street.pose``), the road's network
is swapped for the drawn one, highway-env draws lanes and vehicles, and then the street's furniture
is drawn on top: white stop lines, traffic lights (a dark box with the lit colour), red octagonal
stop signs, white speed-limit plates with the limit (ft/s) written on them, and the cross traffic:
``pharos-street-v1``'s cross vehicles where they are (envs/street/cross_traffic.py), or on v0 a car
drawn in each junction that has cross traffic while the cross direction has green. Everything is
restored afterwards, so the dynamics never see it.
"""

from __future__ import annotations

import math

import numpy as np
import pygame
from highway_env.envs.common.graphics import EnvViewer

from envs.street.road import CROSS_STREET_M, LANE_WIDTH_M, Street
from envs.units import ft_to_m

LIGHT_RGB = {"green": (40, 220, 60), "yellow": (250, 210, 0), "red": (235, 30, 30)}
WHITE = (255, 255, 255)
DARK = (30, 30, 30)
STOP_RED = (200, 20, 20)
CROSS_CAR_RGB = (100, 200, 255)
SIGN_OFFSET_M = LANE_WIDTH_M / 2 + 3.5
"""Signs and lights stand this far to the right of the lane's centre line."""


class StreetViewer(EnvViewer):
    def display(self) -> None:
        env = self.env
        road = env.road
        street: Street = road.street
        saved = [(v.position.copy(), v.heading) for v in road.vehicles]
        physics_network = road.network
        if getattr(road, "drawn", None) is None:
            road.drawn = street.drawn_network()
        try:
            for v in road.vehicles:
                world, heading = street.pose(float(v.position[0]), float(v.position[1]))
                v.position = world
                v.heading = heading + v.heading
            road.network = road.drawn
            offscreen = self.offscreen
            self.offscreen = True  # draw the furniture before the frame goes to a window
            super().display()
            self.offscreen = offscreen
            draw_furniture(self.sim_surface, street, road.time_s, getattr(road, "cross", None))
            if not offscreen:
                self.screen.blit(self.sim_surface, (0, 0))
                pygame.display.flip()
        finally:
            road.network = physics_network
            for v, (position, heading) in zip(road.vehicles, saved):
                v.position = position
                v.heading = heading


def _polygon(surface, centre, radius_m: float, sides: int, colour, rotation: float = 0.0) -> None:
    points = [
        surface.pos2pix(
            centre[0] + radius_m * math.cos(rotation + 2 * math.pi * k / sides),
            centre[1] + radius_m * math.sin(rotation + 2 * math.pi * k / sides),
        )
        for k in range(sides)
    ]
    pygame.draw.polygon(surface, colour, points)


def draw_furniture(surface, street: Street, time_s: float, cross=None) -> None:
    """Stop lines, lights, stop signs, speed signs and cross traffic (``cross``: v1's vehicles), at
    their world positions."""
    for line in street.stop_lines:
        x = ft_to_m(line.line_ft)
        left, _ = street.pose(x, -LANE_WIDTH_M / 2)
        right, heading = street.pose(x, LANE_WIDTH_M / 2)
        pygame.draw.line(surface, WHITE, surface.vec2pix(left), surface.vec2pix(right), max(surface.pix(0.6), 2))
        post, _ = street.pose(x - 1.0, SIGN_OFFSET_M)
        if line.kind == "stop_sign":
            _polygon(surface, post, 2.2, 8, WHITE, math.pi / 8)
            _polygon(surface, post, 1.8, 8, STOP_RED, math.pi / 8)
            continue
        state, _ = line.light(time_s)
        _polygon(surface, post, 2.6, 4, DARK, math.pi / 4)
        pygame.draw.circle(surface, LIGHT_RGB[state], surface.vec2pix(post), max(surface.pix(1.5), 3))
        if cross is None and line.cross_traffic and state == "red":
            middle = ft_to_m((line.line_ft + line.end_ft) / 2)
            centre, heading = street.pose(middle, 0.0)
            _polygon_car(surface, centre, heading + math.pi / 2)
    if cross is not None:
        for v in cross.vehicles():
            x, y = float(v.position[0]), float(v.position[1])
            if abs(y) <= CROSS_STREET_M:
                centre, heading = street.pose(x, y)
                _polygon_car(surface, centre, heading + v.heading)
    for at_ft, limit in street.speed_signs_ft:
        post, _ = street.pose(ft_to_m(at_ft), SIGN_OFFSET_M + 2.0)
        _speed_plate(surface, post, limit)


def _speed_plate(surface, post: np.ndarray, limit_ftps: float) -> None:
    """A white plate with a black border and the limit's number (ft/s), readable at any zoom."""
    if not pygame.font.get_init():
        pygame.font.init()
    size = max(surface.pix(4.0), 15)
    text = pygame.font.Font(None, size).render(f"{limit_ftps:.0f}", True, DARK)
    centre = surface.vec2pix(post)
    plate = text.get_rect(center=centre).inflate(6, 4)
    pygame.draw.rect(surface, WHITE, plate)
    pygame.draw.rect(surface, DARK, plate, 2)
    surface.blit(text, text.get_rect(center=centre))


def _polygon_car(surface, centre: np.ndarray, heading: float) -> None:
    """A cross-traffic car (5 m x 2 m) in the junction."""
    c, s = math.cos(heading), math.sin(heading)
    corners = [(2.5, 1.0), (2.5, -1.0), (-2.5, -1.0), (-2.5, 1.0)]
    points = [surface.pos2pix(centre[0] + c * a - s * b, centre[1] + s * a + c * b) for a, b in corners]
    pygame.draw.polygon(surface, CROSS_CAR_RGB, points)
    pygame.draw.polygon(surface, DARK, points, 1)
