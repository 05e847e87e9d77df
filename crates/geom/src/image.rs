//! 8-bit gray and RGB images and PNG writing.

use std::path::Path;

use crate::error::GeomError;
use crate::io::atomic::write_atomic;
use crate::raster::Mask;

/// Colour layout of an [`Image`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Channels {
    /// One byte per pixel.
    Gray,
    /// Three bytes per pixel: red, green, blue.
    Rgb,
}

impl Channels {
    /// Bytes per pixel.
    pub fn count(self) -> usize {
        match self {
            Channels::Gray => 1,
            Channels::Rgb => 3,
        }
    }
}

/// An 8-bit image, rows stored top to bottom (as in PNG): byte `(row * width + col) * channels +
/// c`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Image {
    /// Number of columns.
    pub width: usize,
    /// Number of rows.
    pub height: usize,
    /// Colour layout.
    pub channels: Channels,
    /// `width * height * channels.count()` bytes.
    pub data: Vec<u8>,
}

impl Image {
    /// An image filled with `fill` (one value per channel).
    pub fn new(width: usize, height: usize, channels: Channels, fill: &[u8]) -> Self {
        assert_eq!(
            fill.len(),
            channels.count(),
            "fill needs one value per channel"
        );
        Image {
            width,
            height,
            channels,
            data: fill.repeat(width * height),
        }
    }

    /// A gray picture of `mask`: set pixels `fg`, the rest `bg`. The mask's row 0 is the bottom
    /// row ([`crate::raster`]), so rows are flipped to put `+y` up in the picture.
    pub fn from_mask(mask: &Mask, fg: u8, bg: u8) -> Self {
        let mut data = Vec::with_capacity(mask.width * mask.height);
        for j in (0..mask.height).rev() {
            data.extend(
                mask.data[j * mask.width..(j + 1) * mask.width]
                    .iter()
                    .map(|&b| if b { fg } else { bg }),
            );
        }
        Image {
            width: mask.width,
            height: mask.height,
            channels: Channels::Gray,
            data,
        }
    }

    /// Encodes the image as PNG bytes.
    pub fn encode_png(&self) -> Result<Vec<u8>, png::EncodingError> {
        let mut bytes = Vec::new();
        let mut enc = png::Encoder::new(&mut bytes, self.width as u32, self.height as u32);
        enc.set_color(match self.channels {
            Channels::Gray => png::ColorType::Grayscale,
            Channels::Rgb => png::ColorType::Rgb,
        });
        enc.set_depth(png::BitDepth::Eight);
        enc.write_header()?.write_image_data(&self.data)?;
        Ok(bytes)
    }

    /// Writes the image as a PNG file, atomically (nothing is left at `path` on failure).
    pub fn write_png(&self, path: &Path) -> Result<(), GeomError> {
        let bytes = self
            .encode_png()
            .map_err(|e| GeomError::io(path, std::io::Error::other(e)))?;
        write_atomic(path, |w| w.write_all(&bytes))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn png_round_trip_keeps_pixels_and_orientation() {
        let mut mask = Mask::new(3, 2);
        mask.data[0] = true; // bottom-left pixel
        let img = Image::from_mask(&mask, 255, 0);
        assert_eq!(
            img.data,
            vec![0, 0, 0, 255, 0, 0],
            "bottom row of the mask is the last PNG row"
        );
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("m.png");
        img.write_png(&path).unwrap();
        let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&path).unwrap()));
        let mut reader = dec.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height), (3, 2));
        assert_eq!(info.color_type, png::ColorType::Grayscale);
        assert_eq!(&buf[..info.buffer_size()], &img.data[..]);

        let rgb = Image::new(2, 2, Channels::Rgb, &[10, 20, 30]);
        assert_eq!(rgb.data.len(), 12);
        assert!(rgb.encode_png().unwrap().starts_with(b"\x89PNG"));
    }
}
