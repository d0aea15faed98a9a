"""An image file's pixels for the test scripts, read with OpenImageIO's Python module (Debian's
python3-openimageio, which `bash run.sh test` installs)."""
import OpenImageIO as oiio


def read_uint8(path):
    """(pixels, colour space): a numpy array [row, top first][x][channel] of the file's 8-bit
    values as stored (no conversion), and the file's colour-space tag (a PNG with an sRGB chunk
    reads as "sRGB")."""
    inp = oiio.ImageInput.open(str(path))
    if inp is None:
        raise RuntimeError(f"{path}: {oiio.geterror()}")
    try:
        pixels = inp.read_image(format="uint8")
        if pixels is None:
            raise RuntimeError(f"{path}: {inp.geterror()}")
        return pixels, inp.spec().getattribute("oiio:ColorSpace")
    finally:
        inp.close()


def png_chunk_types(path):
    """The chunk types of a PNG file, in order ("IHDR", "sRGB", "IDAT", ...). OpenImageIO
    reports an untagged PNG as sRGB too, so whether the file carries the tag is read here."""
    with open(path, "rb") as f:
        data = f.read()
    types, pos = [], 8  # after the signature: length, type, data, CRC per chunk
    while pos + 8 <= len(data):
        n = int.from_bytes(data[pos:pos + 4], "big")
        types.append(data[pos + 4:pos + 8].decode("latin-1"))
        pos += 12 + n
    return types
