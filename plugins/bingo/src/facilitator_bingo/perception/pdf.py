"""A minimal PDF writer for print-ready cards: one card per Letter page, at its true size.

Each page holds one image, stored losslessly (Flate, RGB) so the fiducials print as sharp as in
the PNG, placed at its dots-per-inch size in the middle of the page: printed at 100 % a card
comes out 4.8 inches square. The PDF is built in memory from the standard library's zlib and
written in one piece.
"""

import zlib
from collections.abc import Sequence

import numpy as np

#: US Letter in PDF points (1/72 inch).
PAGE: tuple[float, float] = (612.0, 792.0)


def _image_object(image: np.ndarray) -> bytes:
    height, width = image.shape[:2]
    rgb = np.ascontiguousarray(image[:, :, ::-1])  # BGR → RGB
    data = zlib.compress(rgb.tobytes(), 9)
    head = (
        f"<< /Type /XObject /Subtype /Image /Width {width} /Height {height} "
        f"/ColorSpace /DeviceRGB /BitsPerComponent 8 /Filter /FlateDecode /Length {len(data)} >>"
    )
    return head.encode() + b"\nstream\n" + data + b"\nendstream"


def pages_pdf(images: Sequence[np.ndarray], dpi: int, title: str) -> bytes:
    """A PDF with each BGR ``image`` centred on its own page at ``dpi`` dots per inch."""
    if not images:
        raise ValueError("a PDF needs at least one page")
    # Objects: 1 catalog, 2 page tree, 3 info, then per page: page, contents, image.
    objects: dict[int, bytes] = {}
    kids = []
    for index, image in enumerate(images):
        page, contents, xobject = 4 + 3 * index, 5 + 3 * index, 6 + 3 * index
        kids.append(f"{page} 0 R")
        height, width = image.shape[:2]
        w, h = width * 72 / dpi, height * 72 / dpi
        x, y = (PAGE[0] - w) / 2, (PAGE[1] - h) / 2
        draw = f"q {w:.3f} 0 0 {h:.3f} {x:.3f} {y:.3f} cm /Card Do Q".encode()
        objects[page] = (
            f"<< /Type /Page /Parent 2 0 R /MediaBox [0 0 {PAGE[0]:g} {PAGE[1]:g}] "
            f"/Resources << /XObject << /Card {xobject} 0 R >> >> /Contents {contents} 0 R >>"
        ).encode()
        objects[contents] = f"<< /Length {len(draw)} >>\nstream\n".encode() + draw + b"\nendstream"
        objects[xobject] = _image_object(image)
    objects[1] = b"<< /Type /Catalog /Pages 2 0 R >>"
    objects[2] = f"<< /Type /Pages /Kids [{' '.join(kids)}] /Count {len(kids)} >>".encode()
    safe = title.replace("\\", "\\\\").replace("(", "\\(").replace(")", "\\)")
    objects[3] = f"<< /Title ({safe}) /Producer (facilitator-bingo) >>".encode()

    out = bytearray(b"%PDF-1.4\n%\xe2\xe3\xcf\xd3\n")
    offsets = {}
    for number in sorted(objects):
        offsets[number] = len(out)
        out += f"{number} 0 obj\n".encode() + objects[number] + b"\nendobj\n"
    xref = len(out)
    count = max(objects) + 1
    out += f"xref\n0 {count}\n0000000000 65535 f \n".encode()
    for number in range(1, count):
        out += f"{offsets[number]:010d} 00000 n \n".encode()
    out += (
        f"trailer\n<< /Size {count} /Root 1 0 R /Info 3 0 R >>\nstartxref\n{xref}\n%%EOF\n"
    ).encode()
    return bytes(out)
