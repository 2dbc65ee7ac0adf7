package main

import (
	"bytes"
	"os"
	"path/filepath"
	"strings"
	"testing"

	"github.com/foxglove/mcap/go/mcap"
)

// writeSample writes a small chunked MCAP with the library's writer, CRCs on, and returns its bytes.
func writeSample(t *testing.T, compression mcap.CompressionFormat) []byte {
	t.Helper()
	var buf bytes.Buffer
	w, err := mcap.NewWriter(&buf, &mcap.WriterOptions{Chunked: true, ChunkSize: 512, Compression: compression,
		IncludeCRC: true})
	if err != nil {
		t.Fatal(err)
	}
	must := func(err error) {
		if err != nil {
			t.Fatal(err)
		}
	}
	must(w.WriteHeader(&mcap.Header{Profile: "ros2"}))
	must(w.WriteSchema(&mcap.Schema{ID: 1, Name: "std_msgs/msg/String", Encoding: "ros2msg", Data: []byte("string data")}))
	must(w.WriteChannel(&mcap.Channel{ID: 1, SchemaID: 1, Topic: "/a", MessageEncoding: "cdr"}))
	must(w.WriteChannel(&mcap.Channel{ID: 2, SchemaID: 0, Topic: "/b", MessageEncoding: "cdr"}))
	for i := uint64(0); i < 200; i++ {
		must(w.WriteMessage(&mcap.Message{ChannelID: uint16(1 + i%2), LogTime: 1000 + i, PublishTime: 1000 + i,
			Data: []byte("payload payload payload")}))
	}
	must(w.Close())
	return buf.Bytes()
}

func checkBytes(t *testing.T, data []byte) (int, string) {
	t.Helper()
	path := filepath.Join(t.TempDir(), "x.mcap")
	if err := os.WriteFile(path, data, 0o644); err != nil {
		t.Fatal(err)
	}
	var out, errOut bytes.Buffer
	code := run([]string{path}, &out, &errOut)
	if strings.Contains(out.String(), "goroutine") {
		t.Fatalf("stack trace in output:\n%s", out.String())
	}
	return code, out.String()
}

func TestCleanFiles(t *testing.T) {
	for _, c := range []mcap.CompressionFormat{mcap.CompressionZSTD, mcap.CompressionLZ4, mcap.CompressionNone} {
		code, out := checkBytes(t, writeSample(t, c))
		if code != exitOK || !strings.Contains(out, ": ok (200 messages, 2 channels, ") {
			t.Errorf("%q: code %d, output %q", c, code, out)
		}
	}
}

func TestCorruptions(t *testing.T) {
	clean := writeSample(t, mcap.CompressionZSTD)
	r, err := mcap.NewReader(bytes.NewReader(clean))
	if err != nil {
		t.Fatal(err)
	}
	info, err := r.Info()
	if err != nil {
		t.Fatal(err)
	}
	ci := info.ChunkIndexes[0] // "Chunk": 8+8+8+4 bytes, compression string, records length, records
	mid := ci.ChunkStartOffset + 9 + 28 + 4 + uint64(len(ci.Compression)) + 8 + ci.CompressedSize/2
	flip := func(off uint64) []byte {
		d := bytes.Clone(clean)
		d[off] ^= 0x20
		return d
	}
	cases := []struct {
		name string
		data []byte
		want string
	}{
		{"header byte", flip(8 + 9 + 4 + 1), "data section CRC"},
		{"chunk data", flip(mid), "chunk at offset"},
		{"summary byte", flip(info.Footer.SummaryStart + 9 + 3), "summary CRC"},
		// "Message Index": channel (2), entries length (4), then (log_time, offset) pairs
		{"message index time", flip(ci.MessageIndexOffsets[1] + 9 + 6), "not a message of the channel"},
		{"truncated", clean[:len(clean)/2], "truncated"},
		{"no trailing magic", clean[:len(clean)-8], "expected"},
		{"not mcap", []byte("hello world, not an mcap file"), "magic"},
	}
	for _, c := range cases {
		code, out := checkBytes(t, c.data)
		if code != exitProblem || !strings.Contains(out, c.want) {
			t.Errorf("%s: code %d, output %q", c.name, code, out)
		}
	}
}

func TestUsageAndUnreadable(t *testing.T) {
	var out, errOut bytes.Buffer
	if code := run(nil, &out, &errOut); code != exitUnreadable || !strings.HasPrefix(errOut.String(), "usage:") {
		t.Errorf("no args: code %d, stderr %q", code, errOut.String())
	}
	if code := run([]string{filepath.Join(t.TempDir(), "missing.mcap")}, &out, &errOut); code != exitUnreadable {
		t.Errorf("missing file: code %d", code)
	}
}
