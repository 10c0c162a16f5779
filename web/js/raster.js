// A zoomed raster view shared by the two fill panels: the service's image drawn with square
// pixels, a pixel grid, and overlays drawn in pixel coordinates.

export function createRasterView(canvas, { width, height, zoom }) {
  const ctx = canvas.getContext('2d');
  let image = null; // an HTMLImageElement (the service's PNG) or null
  const view = {
    width,
    height,
    zoom,
    resize(w, h, z) {
      view.width = w;
      view.height = h;
      view.zoom = z;
      canvas.width = w * z;
      canvas.height = h * z;
    },
    setImage(img) {
      image = img;
    },
    /** Pixel indices under a pointer event, or null outside. */
    pixelAt(e) {
      const r = canvas.getBoundingClientRect();
      const x = ((e.clientX - r.left) / r.width) * view.width;
      const y = ((e.clientY - r.top) / r.height) * view.height;
      if (x < 0 || y < 0 || x >= view.width || y >= view.height) return null;
      return { x, y, i: Math.floor(x), j: Math.floor(y) };
    },
    /** Draws the background image, then `overlay(ctx, z)` in pixel units scaled by z. */
    draw(overlay) {
      const z = view.zoom;
      ctx.setTransform(1, 0, 0, 1, 0, 0);
      ctx.fillStyle = '#ffffff';
      ctx.fillRect(0, 0, canvas.width, canvas.height);
      if (image) {
        ctx.imageSmoothingEnabled = false;
        ctx.drawImage(image, 0, 0, view.width * z, view.height * z);
      }
      overlay?.(ctx, z, 'under-grid');
      // Pixel grid
      ctx.strokeStyle = 'rgba(60, 70, 80, 0.28)';
      ctx.lineWidth = 1;
      ctx.beginPath();
      for (let i = 0; i <= view.width; i++) {
        ctx.moveTo(i * z + 0.5, 0);
        ctx.lineTo(i * z + 0.5, view.height * z);
      }
      for (let j = 0; j <= view.height; j++) {
        ctx.moveTo(0, j * z + 0.5);
        ctx.lineTo(view.width * z, j * z + 0.5);
      }
      ctx.stroke();
      overlay?.(ctx, z, 'over-grid');
    },
  };
  view.resize(width, height, zoom);
  return view;
}

export async function imageFromSrc(src) {
  const img = new Image();
  img.src = src;
  await img.decode();
  return img;
}
