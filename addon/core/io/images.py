# SPDX-License-Identifier: GPL-3.0-or-later
"""The one OpenImageIO adapter: image files in and out, atomically, in the project's memory layout.

Memory layout (CONVENTIONS.md section 3): ``(H, W, C) float32``, row 0 at the bottom (v = 0), values
linear. Files store row 0 at the top: this module flips, nowhere else does. Colour maps are written as
sRGB-encoded PNG (8 or 16 bit), linear EXR (half or float) or linear Radiance HDR (environment maps);
data maps (normals, heights, masks) are written without any transfer function and tagged Non-Color.
"""

from pathlib import Path

import numpy as np

from ..colour import linear_to_srgb, srgb_to_linear
from ..errors import DependencyError, TexturyError
from .files import atomic_write

__all__ = ["write_image", "read_image", "resized", "with_text"]

KINDS = ("color", "data")
FORMATS = {".png": (8, 16), ".exr": ("half", "float"), ".hdr": ("float",)}
# Texels encoded and handed to OpenImageIO at a time: the writer's memory stays this small.
STRIP_TEXELS = 1 << 18


def _oiio():
    try:
        import OpenImageIO as oiio
    except ImportError as error:
        raise DependencyError(
            "OpenImageIO is not available in this Python; run inside Blender or install the 'OpenImageIO' "
            "package"
        ) from error
    return oiio


# zlib's level for PNG files: 1, as Blender's own default (15 %) saves them; three times faster to write
# than OpenImageIO's default (6) for a few per cent more bytes.
PNG_COMPRESSION_LEVEL = 1


def write_image(path, pixels, kind="color", bits=None) -> Path:
    """Write ``pixels : (H, W, C) float32`` (linear, row 0 at the bottom) to ``path`` atomically.

    ``kind``: 'color' (PNG sRGB-encoded, EXR linear) or 'data' (values as they are, Non-Color).
    ``bits``: 8 or 16 for PNG (default 8), 'half' or 'float' for EXR (default 'half'). The file appears
    complete or not at all: it is written to a temporary name in the same folder and renamed into place.
    ``returns`` the path.
    """
    oiio = _oiio()
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in FORMATS:
        raise TexturyError(f"Textury writes PNG, EXR or Radiance HDR images, not '{suffix or path.name}'")
    if kind not in KINDS:
        raise TexturyError(f"kind must be one of {KINDS}, not {kind!r}")
    bits = FORMATS[suffix][0] if bits is None else bits
    if bits not in FORMATS[suffix]:
        raise TexturyError(f"{suffix[1:].upper()} images take bits {FORMATS[suffix]}, not {bits!r}")
    pixels = np.asarray(pixels, dtype=np.float32)
    if pixels.ndim == 2:
        pixels = pixels[:, :, None]
    if pixels.ndim != 3 or pixels.shape[2] not in (1, 2, 3, 4) or 0 in pixels.shape:
        raise TexturyError(f"An image needs shape (H, W, 1 to 4), not {pixels.shape}")
    height, width, channels = pixels.shape
    if suffix == ".hdr" and channels != 3:
        raise TexturyError(f"A Radiance HDR image has three channels, not {channels}")
    if suffix == ".png":
        pixel_type = oiio.UINT8 if bits == 8 else oiio.UINT16
    else:
        pixel_type = oiio.HALF if bits == "half" else oiio.FLOAT
    spec = oiio.ImageSpec(width, height, channels, pixel_type)
    if channels == 4:
        spec.alpha_channel = 3
    spec.attribute("oiio:ColorSpace", ("sRGB" if suffix == ".png" else "lin_rec709") if kind == "color" else "Raw")
    if suffix == ".png":
        spec.attribute("png:compressionLevel", PNG_COMPRESSION_LEVEL)
    rows = max(1, STRIP_TEXELS // width)
    with atomic_write(path) as temporary:
        output = oiio.ImageOutput.create(temporary)
        if output is None or not output.open(temporary, spec):
            raise TexturyError(f"Could not write '{path}': {oiio.geterror()}")
        try:
            # Strip by strip from the file's first (top) row, which is memory's last: encoding never holds
            # more than a strip, whatever the image's size.
            for top in range(0, height, rows):
                count = min(rows, height - top)
                strip = pixels[height - top - count:height - top][::-1]
                if not np.isfinite(strip).all():
                    raise TexturyError("The image holds NaN or infinite values; nothing was written")
                if not output.write_scanlines(top, top + strip.shape[0], 0, _encode(strip, suffix, kind)):
                    raise TexturyError(f"Could not write '{path}': {oiio.geterror()}")
        finally:
            output.close()
    return path


def _encode(strip, suffix, kind) -> np.ndarray:
    """One strip of rows ``(h, W, C)`` as the file stores it: PNG clipped to [0, 1], colour sRGB-encoded."""
    if suffix != ".png":
        return np.ascontiguousarray(strip)
    encoded = np.clip(strip, 0.0, 1.0)
    if kind == "color":
        colour_channels = min(strip.shape[2], 3)
        encoded[:, :, :colour_channels] = linear_to_srgb(encoded[:, :, :colour_channels])
    return encoded


def read_image(path, kind="color", max_texels=None) -> np.ndarray:
    """Read any image OpenImageIO reads into ``(H, W, C) float32``, row 0 at the bottom.

    With ``kind`` 'color', 8- and 16-bit files tagged sRGB (or untagged) are decoded to linear; EXR and
    other float files are taken as linear. With 'data' the values are returned as stored. With
    ``max_texels``, a file that says it holds more texels is refused before its pixels are read (a hostile
    header cannot make Textury allocate what the machine does not have).
    """
    oiio = _oiio()
    path = Path(path)
    if not path.is_file():
        raise TexturyError(f"The image '{path}' does not exist")
    image = oiio.ImageInput.open(str(path))
    if image is None:
        raise TexturyError(f"'{path}' is not an image OpenImageIO can read: {oiio.geterror()}")
    try:
        spec = image.spec()
        if max_texels is not None and spec.width * spec.height > max_texels:
            raise TexturyError(f"'{path}' is {spec.width} x {spec.height} texels; at most {max_texels} texels "
                               "are read")
        pixels = image.read_image(oiio.FLOAT)
    finally:
        image.close()
    if pixels is None or getattr(pixels, "size", 0) == 0:
        raise TexturyError(f"'{path}' could not be read: {oiio.geterror() or 'it holds no pixels'}")
    pixels = np.asarray(pixels, dtype=np.float32).reshape(spec.height, spec.width, spec.nchannels)[::-1].copy()
    integer = spec.format.basetype in (oiio.UINT8, oiio.UINT16)
    tagged = spec.getattribute("oiio:ColorSpace") or ""
    if kind == "color" and integer and tagged.lower() not in ("raw", "linear", "lin_rec709", "non-color"):
        colour_channels = min(spec.nchannels, 3)
        pixels[:, :, :colour_channels] = srgb_to_linear(pixels[:, :, :colour_channels])
    return pixels


def resized(pixels, width: int, height: int) -> np.ndarray:
    """``pixels (H, W, C) float32`` scaled to ``width`` x ``height`` with OpenImageIO's filtered resize:
    ``returns (height, width, C) float32``, rows as given (the layout is kept, bottom row first or not)."""
    oiio = _oiio()
    pixels = np.ascontiguousarray(pixels, dtype=np.float32)
    source = oiio.ImageBuf(oiio.ImageSpec(pixels.shape[1], pixels.shape[0], pixels.shape[2], oiio.FLOAT))
    source.set_pixels(oiio.ROI(), pixels)
    target = oiio.ImageBufAlgo.resize(source, roi=oiio.ROI(0, int(width), 0, int(height), 0, 1, 0,
                                                             pixels.shape[2]))
    return np.asarray(target.get_pixels(oiio.FLOAT), dtype=np.float32).reshape(int(height), int(width), -1)


def with_text(pixels, x: int, y: int, text: str, size: int = 16, colour=(1.0, 1.0, 1.0)) -> np.ndarray:
    """``pixels (H, W, 3)`` with ``text`` written in OpenImageIO's own font, its baseline ``y`` texels from
    the top row of the picture as it is shown (memory's last row): ``returns`` a new array."""
    oiio = _oiio()
    top_first = np.ascontiguousarray(np.asarray(pixels, dtype=np.float32)[::-1])
    buffer = oiio.ImageBuf(oiio.ImageSpec(top_first.shape[1], top_first.shape[0], top_first.shape[2], oiio.FLOAT))
    buffer.set_pixels(oiio.ROI(), top_first)
    oiio.ImageBufAlgo.render_text(buffer, int(x), int(y), text, int(size), "", tuple(colour))
    written = np.asarray(buffer.get_pixels(oiio.FLOAT), dtype=np.float32).reshape(top_first.shape)
    return written[::-1].copy()
