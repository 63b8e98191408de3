// A chart canvas's frame at the screen's pixel ratio, and its empty state: what the
// first screen draws before the chart's code (chart.js, loaded with the first curves)
// is there, and what that code draws when it has nothing to show.

/** The canvas sized to its box at the device pixel ratio: {ctx (in CSS pixels), w, h}. */
export function canvasFrame(canvas) {
  const dpr = window.devicePixelRatio || 1;
  const w = canvas.clientWidth;
  const h = canvas.clientHeight;
  if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(h * dpr)) {
    canvas.width = Math.round(w * dpr);
    canvas.height = Math.round(h * dpr);
  }
  const ctx = canvas.getContext('2d');
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  return { ctx, w, h };
}

/** A blank chart with `text` in its middle. */
export function paintEmpty(canvas, text) {
  const { ctx, w, h } = canvasFrame(canvas);
  ctx.clearRect(0, 0, w, h);
  ctx.fillStyle = '#fff';
  ctx.fillRect(0, 0, w, h);
  centredText(ctx, w, h, text);
}

/** `text` in the middle of a chart's frame, in the chart's type. */
export function centredText(ctx, w, h, text) {
  ctx.font = '11px system-ui, sans-serif';
  ctx.fillStyle = '#475467';
  ctx.textAlign = 'center';
  ctx.fillText(text, w / 2, h / 2);
}
