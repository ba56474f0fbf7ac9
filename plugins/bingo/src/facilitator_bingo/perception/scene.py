"""The camera and room around a synthetic photo: poses, table tops, light, lens and sensor.

Everything here is a small, seeded image-making step the photo makers chain together; each
takes a ``numpy`` generator so a photo is reproducible from its seed.
"""

import math
from typing import Final

import cv2
import numpy as np

#: Focal length in pixels of the simulated 1280×720 camera (about 60° across).
FOCAL: Final = 1100.0
#: Side of a printed card's cell in metres (0.6 inch).
CELL_METRES: Final = 0.01524


def pose_homography(
    size: tuple[int, int],
    centre: tuple[float, float],
    cell_pixels: float,
    rotation: float,
    tilt: float,
    tilt_direction: float,
    pivot: tuple[float, float] = (2.5, 2.5),
) -> np.ndarray:
    """Homography from card units (cells, grid origin) to the pixels of a ``size`` frame.

    The card is a plane ``tilt`` degrees away from facing the camera (about an axis at
    ``tilt_direction`` degrees), turned ``rotation`` degrees within its plane, with ``pivot``
    seen at ``centre`` and cells about ``cell_pixels`` across there.
    """
    width, height = size
    psi, theta, phi = (math.radians(a) for a in (rotation, tilt, tilt_direction))
    spin = np.array(
        [[math.cos(psi), -math.sin(psi), 0], [math.sin(psi), math.cos(psi), 0], [0, 0, 1]]
    )
    axis = np.array([math.cos(phi), math.sin(phi), 0.0])
    tilt_matrix, _ = cv2.Rodrigues(axis * theta)
    rotation_matrix = tilt_matrix @ spin
    depth = FOCAL * CELL_METRES / cell_pixels
    principal = np.array([width / 2, height / 2])
    offset = (np.asarray(centre) - principal) * depth / FOCAL
    translation = np.array([offset[0], offset[1], depth])
    units = np.array([[0, 0], [5, 0], [5, 5], [0, 5]], dtype=np.float64)
    plane = np.column_stack([(units - pivot) * CELL_METRES, np.zeros(4)])
    points = plane @ rotation_matrix.T + translation
    pixels = FOCAL * points[:, :2] / points[:, 2:3] + principal
    return cv2.getPerspectiveTransform(units.astype(np.float32), pixels.astype(np.float32))


def project(homography: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Apply a homography to an (N, 2) array of points."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 1, 2)
    return cv2.perspectiveTransform(pts, homography).reshape(-1, 2)


def inside(points: np.ndarray, size: tuple[int, int], margin: float) -> bool:
    """Whether every one of ``points`` (N, 2) lies in the frame, ``margin`` pixels from its edge."""
    width, height = size
    return bool(
        np.all(points[:, 0] >= margin)
        and np.all(points[:, 0] <= width - 1 - margin)
        and np.all(points[:, 1] >= margin)
        and np.all(points[:, 1] <= height - 1 - margin)
    )


def in_frame(quad: np.ndarray, size: tuple[int, int]) -> float:
    """The share of the convex quadrilateral ``quad`` (4, 2) that lies inside the frame."""
    width, height = size
    frame = np.array([[0, 0], [width, 0], [width, height], [0, height]], np.float32)
    area = abs(cv2.contourArea(quad.astype(np.float32)))
    if area <= 0:
        return 0.0
    overlap, _ = cv2.intersectConvexConvex(quad.astype(np.float32), frame)
    return float(overlap) / area


def at_edge(
    rng: np.random.Generator,
    size: tuple[int, int],
    cell_pixels: float,
    rotation: float,
    tilt: float,
    tilt_direction: float,
    reach: tuple[float, float],
    extent: tuple[float, float],
) -> np.ndarray:
    """A pose (as :func:`pose_homography`) that puts a card across an edge of the frame.

    ``extent`` is the card's paper (lowest and highest coordinate, in cells); it reaches past
    a random edge by ``reach`` (a range, in cells) at a random place along it.
    """
    width, height = size
    lo, hi = extent
    paper = np.array([[lo, lo], [hi, lo], [hi, hi], [lo, hi]], np.float64)
    middle = (width / 2, height / 2)
    pose = pose_homography(size, middle, cell_pixels, rotation, tilt, tilt_direction)
    corners = project(pose, paper)
    edge = int(rng.integers(4))
    past = rng.uniform(*reach) * cell_pixels
    along = (rng.uniform(0, width), rng.uniform(0, height))
    if edge == 0:
        centre = (along[0], middle[1] - past - corners[:, 1].min())
    elif edge == 1:
        centre = (along[0], middle[1] + height - 1 + past - corners[:, 1].max())
    elif edge == 2:
        centre = (middle[0] - past - corners[:, 0].min(), along[1])
    else:
        centre = (middle[0] + width - 1 + past - corners[:, 0].max(), along[1])
    return pose_homography(size, centre, cell_pixels, rotation, tilt, tilt_direction)


def _smooth_noise(rng: np.random.Generator, size: tuple[int, int], scale: int) -> np.ndarray:
    """Noise in [-1, 1] with features about ``scale`` pixels across."""
    width, height = size
    coarse = rng.standard_normal((max(2, height // scale + 2), max(2, width // scale + 2)))
    field = cv2.resize(coarse.astype(np.float32), (width, height), interpolation=cv2.INTER_CUBIC)
    return np.clip(field / 2.5, -1, 1)


def table_top(rng: np.random.Generator, size: tuple[int, int]) -> np.ndarray:
    """A table surface: wood grain or a plain cloth of a random colour, as float BGR 0–255."""
    width, height = size
    small = (width // 4, height // 4)
    if rng.random() < 0.5:
        base = np.array([rng.uniform(30, 90), rng.uniform(70, 130), rng.uniform(110, 190)])
        angle = rng.uniform(0, math.pi)
        yy, xx = np.mgrid[0 : small[1], 0 : small[0]].astype(np.float32)
        along = xx * math.cos(angle) + yy * math.sin(angle)
        warp = 6 * _smooth_noise(rng, small, 40)
        grain = np.sin((along + warp) * rng.uniform(0.15, 0.5)) * 0.5 + 0.5
        shade = 0.8 + 0.25 * grain + 0.08 * _smooth_noise(rng, small, 8)
    else:
        base = rng.uniform(40, 235, size=3)
        shade = 1.0 + 0.04 * _smooth_noise(rng, small, 3) + 0.05 * _smooth_noise(rng, small, 60)
    image = shade[:, :, None] * base[None, None, :]
    return cv2.resize(image.astype(np.float32), size, interpolation=cv2.INTER_LINEAR)


def clutter(rng: np.random.Generator, image: np.ndarray, keep_out: np.ndarray, cell: float) -> None:
    """Things left on the table away from the cards: papers, cups, pens and loose red markers.

    ``keep_out`` is a uint8 mask of the frame (non-zero where the cards lie).
    """
    height, width = image.shape[:2]
    for _ in range(int(rng.integers(0, 8))):
        layer = np.zeros((height, width), np.uint8)
        x, y = float(rng.uniform(0, width)), float(rng.uniform(0, height))
        kind = rng.choice(["chip", "chip", "paper", "cup", "pen"])
        colour = rng.uniform(20, 240, size=3)
        if kind == "chip":
            colour = np.array([rng.uniform(20, 80), rng.uniform(10, 60), rng.uniform(150, 235)])
            radius = cell * rng.uniform(0.28, 0.42)
            cv2.ellipse(
                layer,
                (round(x), round(y)),
                (round(radius), round(radius * rng.uniform(0.7, 1))),
                float(rng.uniform(0, 180)),
                0,
                360,
                255,
                -1,
                cv2.LINE_AA,
            )
        elif kind == "paper":
            colour = np.full(3, rng.uniform(200, 250))
            box = (
                (x, y),
                (float(rng.uniform(2, 6) * cell), float(rng.uniform(2, 6) * cell)),
                float(rng.uniform(0, 180)),
            )
            cv2.fillConvexPoly(layer, cv2.boxPoints(box).astype(np.int32), 255, cv2.LINE_AA)
        elif kind == "cup":
            radius = cell * rng.uniform(1.2, 2.5)
            cv2.circle(layer, (round(x), round(y)), round(radius), 255, -1, cv2.LINE_AA)
        else:
            angle = rng.uniform(0, math.pi)
            length = cell * rng.uniform(3, 7)
            end = (round(x + length * math.cos(angle)), round(y + length * math.sin(angle)))
            cv2.line(layer, (round(x), round(y)), end, 255, max(2, round(cell * 0.3)), cv2.LINE_AA)
        ys, xs = np.nonzero(layer)
        if ys.size == 0 or np.any(keep_out[ys, xs]):
            continue
        bounds = (slice(ys.min(), ys.max() + 1), slice(xs.min(), xs.max() + 1))
        alpha = layer[bounds].astype(np.float32)[:, :, None] / 255
        image[bounds] = image[bounds] * (1 - alpha) + alpha * colour
        if kind == "paper":  # lines of print on the paper
            for row in range(int(rng.integers(2, 6))):
                yline = ys.min() + (row + 1) * (ys.max() - ys.min()) / 7
                cv2.line(
                    image,
                    (int(xs.min() + cell / 2), int(yline)),
                    (int(xs.max() - cell), int(yline)),
                    (60, 60, 60),
                    max(1, round(cell * 0.08)),
                )


def lighting(
    rng: np.random.Generator, image: np.ndarray, *, strength: float, shadow: bool, cell: float
) -> None:
    """Uneven, tinted light: a gradient, a lamp's bright spot and perhaps a soft shadow."""
    height, width = image.shape[:2]
    # The light varies smoothly: work at a quarter of the size, then enlarge.
    small = (max(2, width // 4), max(2, height // 4))
    yy, xx = np.mgrid[0 : small[1], 0 : small[0]].astype(np.float32)
    xx /= small[0]
    yy /= small[1]
    gain = rng.uniform(0.75, 1.1) - 0.35 * strength * rng.random()
    slope = strength * rng.uniform(-0.45, 0.45, size=2)
    field = gain * (1 + slope[0] * (xx - 0.5) + slope[1] * (yy - 0.5))
    spot_x, spot_y, spread = rng.uniform(0, 1), rng.uniform(0, 1), rng.uniform(0.2, 0.6)
    field *= 1 + strength * rng.uniform(0, 0.4) * np.exp(
        -((xx - spot_x) ** 2 + (yy - spot_y) ** 2) / (2 * spread**2)
    )
    if shadow:
        mask = np.zeros(small[::-1], np.float32)
        quarter = cell / 4
        centre = (rng.uniform(0, small[0]), rng.uniform(0, small[1]))
        box = (
            centre,
            (float(rng.uniform(3, 10) * quarter), float(rng.uniform(1.5, 4) * quarter)),
            float(rng.uniform(0, 180)),
        )
        cv2.fillConvexPoly(mask, cv2.boxPoints(box).astype(np.int32), 1.0, cv2.LINE_AA)
        mask = cv2.GaussianBlur(mask, (0, 0), max(0.5, quarter * rng.uniform(0.6, 1.5)))
        field *= 1 - rng.uniform(0.15, 0.4) * mask
    field = cv2.resize(field.astype(np.float32), (width, height), interpolation=cv2.INTER_LINEAR)
    tint = (1 + strength * rng.uniform(-0.12, 0.12, size=3)).astype(np.float32)
    image *= field[:, :, None] * tint[None, None, :]


def lens_and_sensor(
    rng: np.random.Generator,
    image: np.ndarray,
    *,
    blur: float,
    motion: float,
    noise: float,
    jpeg: int,
) -> np.ndarray:
    """Optics blur (``blur`` px Gaussian σ, ``motion`` px streak), sensor noise, JPEG: uint8."""
    if blur > 0:
        image = cv2.GaussianBlur(image, (0, 0), blur)
    if motion >= 1:
        length = max(2, round(motion))
        kernel: np.ndarray = np.zeros((length, length), np.float32)
        kernel[length // 2, :] = 1 / length
        rotation = cv2.getRotationMatrix2D(
            ((length - 1) / 2, (length - 1) / 2), rng.uniform(0, 180), 1
        )
        kernel = cv2.warpAffine(kernel, rotation, (length, length))
        image = cv2.filter2D(image, -1, kernel / max(kernel.sum(), 1e-6))
    # Shot noise grows with the signal, read noise does not; both are Gaussian, so one draw
    # with their combined spread serves.
    image = image.astype(np.float32)
    spread = cv2.sqrt(np.maximum(image, 0) * np.float32((0.25 * noise) ** 2) + np.float32(noise**2))
    frame = image + rng.standard_normal(image.shape, dtype=np.float32) * spread
    frame = np.clip(frame, 0, 255).astype(np.uint8)
    ok, encoded = cv2.imencode(".jpg", frame, [cv2.IMWRITE_JPEG_QUALITY, int(jpeg)])
    if not ok:  # pragma: no cover - OpenCV always encodes a valid uint8 image
        raise RuntimeError("JPEG encoding failed")
    decoded = cv2.imdecode(encoded, cv2.IMREAD_COLOR)
    if decoded is None:  # pragma: no cover - OpenCV decodes the JPEG it just encoded
        raise RuntimeError("JPEG decoding failed")
    return decoded
