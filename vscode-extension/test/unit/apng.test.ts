// APNG assembly, checked by reading the chunks back (and each frame is a real PNG from zlib).
import assert from 'node:assert/strict';
import { test } from 'node:test';
import * as zlib from 'zlib';
import { assembleApng, crc32, readChunks } from '../../src/apng';

function chunk(type: string, data: Buffer): Buffer {
  const len = Buffer.alloc(4);
  len.writeUInt32BE(data.length);
  const crc = Buffer.alloc(4);
  crc.writeUInt32BE(crc32(Buffer.concat([Buffer.from(type, 'latin1'), data])));
  return Buffer.concat([len, Buffer.from(type, 'latin1'), data, crc]);
}

/** A w x h RGB PNG filled with one colour. */
function png(w: number, h: number, rgb: [number, number, number]): Buffer {
  const ihdr = Buffer.alloc(13);
  ihdr.writeUInt32BE(w, 0);
  ihdr.writeUInt32BE(h, 4);
  ihdr.set([8, 2, 0, 0, 0], 8);
  const rows = Buffer.concat(Array.from({ length: h }, () => Buffer.from([0, ...Array.from({ length: w }, () => rgb).flat()])));
  return Buffer.concat([Buffer.from([137, 80, 78, 71, 13, 10, 26, 10]), chunk('IHDR', ihdr), chunk('IDAT', zlib.deflateSync(rows)), chunk('IEND', Buffer.alloc(0))]);
}

test('crc32 matches the PNG specification\'s check value', () => {
  assert.equal(crc32(Buffer.from('123456789')), 0xcbf43926);
});

test('frames become fcTL + IDAT, then fcTL + fdAT, with consecutive sequence numbers', () => {
  const frames = [png(4, 3, [255, 0, 0]), png(4, 3, [0, 255, 0]), png(4, 3, [0, 0, 255])];
  const out = assembleApng(frames, 125);
  const chunks = readChunks(out); // also verifies every CRC
  assert.deepEqual(chunks.map((c) => c.type), ['IHDR', 'acTL', 'fcTL', 'IDAT', 'fcTL', 'fdAT', 'fcTL', 'fdAT', 'IEND']);
  const actl = chunks[1].data;
  assert.equal(actl.readUInt32BE(0), 3);
  const seqs = chunks.filter((c) => c.type === 'fcTL' || c.type === 'fdAT').map((c) => c.data.readUInt32BE(0));
  assert.deepEqual(seqs, [0, 1, 2, 3, 4]);
  const fctl = chunks[2].data;
  assert.deepEqual([fctl.readUInt32BE(4), fctl.readUInt32BE(8), fctl.readUInt16BE(20), fctl.readUInt16BE(22)], [4, 3, 125, 1000]);
  // The pixels of frame 2 survive: inflate its fdAT payload.
  const rows = zlib.inflateSync(chunks[7].data.subarray(4));
  assert.deepEqual([...rows.subarray(0, 4)], [0, 0, 0, 255]);
});

test('frames of different sizes are refused', () => {
  assert.throws(() => assembleApng([png(4, 3, [0, 0, 0]), png(3, 3, [0, 0, 0])], 100), /differs from frame 0/);
  assert.throws(() => readChunks(Buffer.from('not a png')), /not a PNG/);
});
