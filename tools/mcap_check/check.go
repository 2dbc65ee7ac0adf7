package main

// The checks, written from the MCAP specification (https://mcap.dev/spec); section names in the
// comments are the spec's. Parsing, decompression and chunk CRCs are the library's.

import (
	"bufio"
	"bytes"
	"encoding/binary"
	"errors"
	"fmt"
	"hash/crc32"
	"io"
	"os"

	"github.com/foxglove/mcap/go/mcap"
)

const (
	maxProblems = 20        // per file; the rest are counted in one last line
	maxChunk    = 256 << 20 // bytes; a larger uncompressed_size is taken as corrupt, not allocated
)

// report is the outcome for one file.
type report struct {
	problems                   []string
	dropped                    int
	messages, channels, chunks int
}

func (r *report) add(format string, args ...any) {
	if len(r.problems) < maxProblems {
		r.problems = append(r.problems, fmt.Sprintf(format, args...))
	} else {
		r.dropped++
	}
}

// chunkInfo is what the stream pass saw of one Chunk record, keyed by its file offset.
type chunkInfo struct {
	start, end               uint64
	compression              string
	compressed, uncompressed uint64
}

// stream holds what the stream pass counted.
type stream struct {
	complete              bool // the lexer reached the end of the file
	partial               bool // some chunk could not be read whole: its records are not counted
	schemas, channels     map[uint16]bool
	perChannel            map[uint16]uint64
	messages              uint64
	minLog, maxLog        uint64
	chunks                map[uint64]chunkInfo
	metadata, attachments uint32
	last                  *chunkMessages // the chunk whose Message Index records may follow
}

// chunkMessages are the messages of one chunk by offset in its uncompressed records, to check the
// Message Index records after it against ("Message Index": offset into the uncompressed records).
type chunkMessages struct {
	at         uint64
	byOffset   map[uint64][2]uint64 // offset -> channel id, log_time
	perChannel map[uint16]int
	indexed    map[uint16]bool
}

// countingReader tells the file offset the lexer has consumed (it reads records exactly).
type countingReader struct {
	r io.Reader
	n int64
}

func (c *countingReader) Read(p []byte) (int, error) {
	n, err := c.r.Read(p)
	c.n += int64(n)
	return n, err
}

// checkFile runs both passes; err is set only when the file cannot be opened or read at all.
func checkFile(path string) (rep *report, err error) {
	f, err := os.Open(path)
	if err != nil {
		return nil, err
	}
	defer f.Close()
	info, err := f.Stat()
	if err != nil {
		return nil, err
	}
	if !info.Mode().IsRegular() {
		return nil, fmt.Errorf("not a regular file")
	}
	if _, err := f.ReadAt(make([]byte, 1), 0); err != nil && info.Size() > 0 {
		return nil, err
	}
	rep = &report{}
	defer func() { // malformed input must end in a problem line, never a stack trace
		if p := recover(); p != nil {
			rep.add("library failed on malformed input: %v", p)
		}
		if rep.dropped > 0 {
			rep.problems = append(rep.problems, fmt.Sprintf("... and %d more problems", rep.dropped))
		}
	}()
	s := streamPass(f, info.Size(), rep)
	indexedPass(f, info.Size(), s, rep)
	rep.messages, rep.channels, rep.chunks = int(s.messages), len(s.channels), len(s.chunks)
	return rep, nil
}

// streamPass reads every record in file order ("Records", "Chunk", "Data End", "Footer").
func streamPass(f *os.File, size int64, rep *report) *stream {
	s := &stream{schemas: map[uint16]bool{}, channels: map[uint16]bool{}, perChannel: map[uint16]uint64{},
		chunks: map[uint64]chunkInfo{}}
	cr := &countingReader{r: bufio.NewReaderSize(io.NewSectionReader(f, 0, size), 1<<16)}
	lex, err := mcap.NewLexer(cr, &mcap.LexerOptions{
		EmitChunks:    true, // chunks are opened below, one sub-lexer each, to know their bounds
		MaxRecordSize: int(size),
		AttachmentCallback: func(*mcap.AttachmentReader) error {
			s.attachments++
			return nil
		},
	})
	if err != nil {
		rep.add("leading magic: %v", err) // "Magic": the file starts with it
		return s
	}
	defer lex.Close()
	var last mcap.TokenType = -1
	dataEnd, afterDataEnd, footerAt := int64(-1), int64(0), int64(-1)
	var dataCRC uint32
	var footer *mcap.Footer
	buf := make([]byte, 1<<16)
	for n := 0; ; n++ {
		tok, rec, err := lex.Next(buf)
		if errors.Is(err, io.EOF) {
			break
		}
		if err != nil {
			rep.add("record after offset %d: %v", cr.n, err)
			return s
		}
		if cap(rec) > cap(buf) {
			buf = rec
		}
		at := cr.n - 9 - int64(len(rec)) // every record: opcode (1 byte), length (8 bytes), body
		if n == 0 && tok != mcap.TokenHeader {
			rep.add("first record is %v at offset %d, not a header", tok, at) // "Header"
		}
		if last == mcap.TokenFooter {
			rep.add("%v record at offset %d after the footer", tok, at)
		}
		last = tok
		if tok != mcap.TokenMessageIndex {
			s.closeChunk(rep)
		}
		switch tok {
		case mcap.TokenSchema, mcap.TokenChannel, mcap.TokenMessage:
			s.record(tok, rec, fmt.Sprintf("offset %d", at), nil, rep)
		case mcap.TokenChunk:
			s.chunk(uint64(at), rec, rep)
		case mcap.TokenMessageIndex:
			s.messageIndex(at, rec, rep)
		case mcap.TokenMetadata:
			s.metadata++
		case mcap.TokenDataEnd:
			de, err := mcap.ParseDataEnd(rec)
			if err != nil {
				rep.add("data end at offset %d: %v", at, err)
				break
			}
			dataEnd, afterDataEnd, dataCRC = at, cr.n, de.DataSectionCRC
		case mcap.TokenFooter:
			if footer, err = mcap.ParseFooter(rec); err != nil {
				rep.add("footer at offset %d: %v", at, err)
			}
			footerAt = at
		}
	}
	s.closeChunk(rep)
	s.complete = true
	if last != mcap.TokenFooter || footer == nil { // "Footer": the last record
		rep.add("last record is %v, not a footer", last)
		return s
	}
	// "Magic": the file ends with it, right after the 20-byte footer body
	tail := make([]byte, len(mcap.Magic))
	if end := footerAt + 9 + 20; end+8 != size {
		rep.add("file is %d bytes, expected %d (footer at %d + trailing magic)", size, end+8, footerAt)
	} else if _, err := f.ReadAt(tail, end); err != nil || !bytes.Equal(tail, mcap.Magic) {
		rep.add("trailing magic missing: %q", tail)
	}
	// "Data End": data_section_crc is the CRC32 of every byte before the Data End record, 0 = not computed
	if dataEnd < 0 {
		rep.add("no data end record")
	} else if dataCRC != 0 {
		if got := crcOf(f, 0, dataEnd); got != dataCRC {
			rep.add("data section CRC %08x, data end record says %08x", got, dataCRC)
		}
	}
	// "Footer": summary_start is the offset right after Data End (0 = no summary); summary_crc covers
	// the summary section and the footer up to and including summary_offset_start, 0 = not computed
	if footer.SummaryStart != 0 && dataEnd >= 0 && int64(footer.SummaryStart) != afterDataEnd {
		rep.add("footer summary_start %d, data end record ends at %d", footer.SummaryStart, afterDataEnd)
	}
	if footer.SummaryStart != 0 && footer.SummaryCRC != 0 && int64(footer.SummaryStart) < footerAt {
		if got := crcOf(f, int64(footer.SummaryStart), footerAt+9+16); got != footer.SummaryCRC {
			rep.add("summary CRC %08x, footer says %08x", got, footer.SummaryCRC)
		}
	}
	return s
}

// chunk opens one Chunk record ("Chunk") with its own lexer, which decompresses it and checks
// uncompressed_crc, and checks each record it holds.
func (s *stream) chunk(at uint64, rec []byte, rep *report) {
	where := fmt.Sprintf("chunk at offset %d", at)
	c, err := mcap.ParseChunk(rec)
	if err != nil {
		rep.add("%s: %v", where, err)
		s.partial = true
		return
	}
	s.chunks[at] = chunkInfo{start: c.MessageStartTime, end: c.MessageEndTime,
		compression: c.Compression, compressed: uint64(len(c.Records)), uncompressed: c.UncompressedSize}
	switch mcap.CompressionFormat(c.Compression) { // "Chunk": compression "" (none), "zstd" or "lz4"
	case mcap.CompressionNone, mcap.CompressionZSTD, mcap.CompressionLZ4:
	default:
		rep.add("%s: compression %q is not one the library decodes", where, c.Compression)
		s.partial = true
		return
	}
	prefix := make([]byte, 9)
	prefix[0] = byte(mcap.OpChunk)
	binary.LittleEndian.PutUint64(prefix[1:], uint64(len(rec)))
	sub, err := mcap.NewLexer(io.MultiReader(bytes.NewReader(prefix), bytes.NewReader(rec)),
		&mcap.LexerOptions{SkipMagic: true, ValidateChunkCRCs: true, MaxDecompressedChunkSize: maxChunk})
	if err != nil {
		rep.add("%s: %v", where, err)
		return
	}
	defer sub.Close()
	cm := &chunkMessages{at: at, byOffset: map[uint64][2]uint64{}, perChannel: map[uint16]int{},
		indexed: map[uint16]bool{}}
	for pos := uint64(0); ; {
		tok, inner, err := sub.Next(nil)
		if errors.Is(err, io.EOF) {
			s.last = cm
			return
		}
		if err != nil {
			rep.add("%s: %v", where, err)
			s.partial = true
			return
		}
		switch tok { // "Chunk": records holds Schema, Channel and Message records only
		case mcap.TokenSchema, mcap.TokenChannel:
			s.record(tok, inner, where, c, rep)
		case mcap.TokenMessage:
			if m := s.record(tok, inner, where, c, rep); m != nil {
				cm.byOffset[pos] = [2]uint64{uint64(m.ChannelID), m.LogTime}
				cm.perChannel[m.ChannelID]++
			}
		default:
			rep.add("%s: holds a %v record", where, tok)
		}
		pos += 9 + uint64(len(inner))
	}
}

// messageIndex checks one Message Index record against the chunk before it: every entry is the
// offset and log_time of a message of that channel, one entry per message ("Message Index").
func (s *stream) messageIndex(at int64, rec []byte, rep *report) {
	mi, err := mcap.ParseMessageIndex(rec)
	if err != nil {
		rep.add("message index at offset %d: %v", at, err)
		return
	}
	cm := s.last
	if cm == nil {
		return // no chunk before it was read whole
	}
	where := fmt.Sprintf("message index at offset %d (channel %d, chunk at %d)", at, mi.ChannelID, cm.at)
	if cm.indexed[mi.ChannelID] {
		rep.add("%s: a second one for this channel", where)
	}
	cm.indexed[mi.ChannelID] = true
	if len(mi.Records) != cm.perChannel[mi.ChannelID] {
		rep.add("%s: %d entries for %d messages", where, len(mi.Records), cm.perChannel[mi.ChannelID])
	}
	for _, e := range mi.Records {
		if m, ok := cm.byOffset[e.Offset]; !ok || m != [2]uint64{uint64(mi.ChannelID), e.Timestamp} {
			rep.add("%s: entry (log_time %d, offset %d) is not a message of the channel with that time",
				where, e.Timestamp, e.Offset)
			return
		}
	}
}

// closeChunk: once the Message Index records after a chunk are over, each channel with messages
// in the chunk must have had one ("Message Index"; a chunk with none at all is simply unindexed).
func (s *stream) closeChunk(rep *report) {
	if cm := s.last; cm != nil && len(cm.indexed) > 0 {
		for ch := range cm.perChannel {
			if !cm.indexed[ch] {
				rep.add("chunk at offset %d: no message index for channel %d", cm.at, ch)
			}
		}
	}
	s.last = nil
}

// record checks one Schema, Channel or Message record ("Schema", "Channel", "Message").
func (s *stream) record(tok mcap.TokenType, rec []byte, where string, c *mcap.Chunk, rep *report) *mcap.Message {
	switch tok {
	case mcap.TokenSchema:
		sc, err := mcap.ParseSchema(rec)
		if err != nil {
			rep.add("%s: schema: %v", where, err)
			return nil
		}
		if sc.ID == 0 { // "Schema": id 0 is reserved for "no schema"
			rep.add("%s: schema %q has the reserved id 0", where, sc.Name)
		}
		s.schemas[sc.ID] = true
	case mcap.TokenChannel:
		ch, err := mcap.ParseChannel(rec)
		if err != nil {
			rep.add("%s: channel: %v", where, err)
			return nil
		}
		if ch.SchemaID != 0 && !s.schemas[ch.SchemaID] { // "Channel": its schema precedes it
			rep.add("%s: channel %d %s references schema %d not seen before it", where, ch.ID, ch.Topic, ch.SchemaID)
		}
		s.channels[ch.ID] = true
	case mcap.TokenMessage:
		m, err := mcap.ParseMessage(rec)
		if err != nil {
			rep.add("%s: message: %v", where, err)
			return nil
		}
		if !s.channels[m.ChannelID] { // "Message": its channel precedes it
			rep.add("%s: message references channel %d not seen before it", where, m.ChannelID)
		}
		if c != nil && (m.LogTime < c.MessageStartTime || m.LogTime > c.MessageEndTime) {
			rep.add("%s: message log_time %d outside the chunk's [%d, %d]", where, m.LogTime,
				c.MessageStartTime, c.MessageEndTime)
		}
		if s.messages == 0 || m.LogTime < s.minLog {
			s.minLog = m.LogTime
		}
		if m.LogTime > s.maxLog {
			s.maxLog = m.LogTime
		}
		s.messages++
		s.perChannel[m.ChannelID]++
		return m
	}
	return nil
}

// indexedPass reads the file through its summary section ("Summary Section", "Statistics",
// "Chunk Index", "Message Index") and compares it with what the stream pass counted.
func indexedPass(f *os.File, size int64, s *stream, rep *report) {
	r, err := mcap.NewReader(io.NewSectionReader(f, 0, size))
	if err != nil {
		rep.add("reader: %v", err)
		return
	}
	defer r.Close()
	info, err := r.Info()
	if err != nil {
		rep.add("summary: %v", err)
		return
	}
	if info.Footer == nil || info.Footer.SummaryStart == 0 {
		rep.add("no summary section")
		return
	}
	if st := info.Statistics; st == nil {
		rep.add("summary has no statistics record")
	} else if s.complete && !s.partial {
		s.compareStatistics(st, rep)
	}
	if s.complete && len(info.ChunkIndexes) != len(s.chunks) {
		rep.add("%d chunk index records for %d chunks", len(info.ChunkIndexes), len(s.chunks))
	}
	for _, ci := range info.ChunkIndexes {
		checkChunkIndex(f, ci, s, rep)
	}
	// the reader's own index-driven iteration, in log-time order
	it, err := r.Messages(mcap.UsingIndex(true), mcap.InOrder(mcap.LogTimeOrder))
	if err != nil {
		rep.add("indexed read: %v", err)
		return
	}
	var n, prev uint64
	for {
		_, _, m, err := it.Next(nil)
		if errors.Is(err, io.EOF) {
			break
		}
		if err != nil {
			rep.add("indexed read, after %d messages: %v", n, err)
			return
		}
		if n > 0 && m.LogTime < prev {
			rep.add("indexed read: log_time %d after %d (message %d)", m.LogTime, prev, n)
		}
		prev = m.LogTime
		n++
	}
	if s.complete && !s.partial && n != s.messages {
		rep.add("indexed read yields %d messages, the stream holds %d", n, s.messages)
	}
}

// compareStatistics: "Statistics" counts what the file holds.
func (s *stream) compareStatistics(st *mcap.Statistics, rep *report) {
	cmp := func(what string, stated, counted uint64) {
		if stated != counted {
			rep.add("statistics %s %d, counted %d", what, stated, counted)
		}
	}
	cmp("message_count", st.MessageCount, s.messages)
	cmp("schema_count", uint64(st.SchemaCount), uint64(len(s.schemas)))
	cmp("channel_count", uint64(st.ChannelCount), uint64(len(s.channels)))
	cmp("chunk_count", uint64(st.ChunkCount), uint64(len(s.chunks)))
	cmp("metadata_count", uint64(st.MetadataCount), uint64(s.metadata))
	cmp("attachment_count", uint64(st.AttachmentCount), uint64(s.attachments))
	if s.messages > 0 {
		cmp("message_start_time", st.MessageStartTime, s.minLog)
		cmp("message_end_time", st.MessageEndTime, s.maxLog)
	}
	if len(st.ChannelMessageCounts) > 0 { // an empty map means "not available"
		for id := range s.channels {
			cmp(fmt.Sprintf("channel_message_counts[%d]", id), st.ChannelMessageCounts[id], s.perChannel[id])
		}
		for id := range st.ChannelMessageCounts {
			if !s.channels[id] {
				rep.add("statistics count messages of channel %d, which has no channel record", id)
			}
		}
	}
}

// checkChunkIndex: a Chunk Index points at its Chunk record and at one Message Index per channel.
func checkChunkIndex(f *os.File, ci *mcap.ChunkIndex, s *stream, rep *report) {
	where := fmt.Sprintf("chunk index for offset %d", ci.ChunkStartOffset)
	op, n, err := recordAt(f, ci.ChunkStartOffset)
	switch {
	case err != nil:
		rep.add("%s: %v", where, err)
	case op != mcap.OpChunk:
		rep.add("%s: record there is %v, not a chunk", where, op)
	case 9+n != ci.ChunkLength:
		rep.add("%s: chunk record is %d bytes, chunk_length says %d", where, 9+n, ci.ChunkLength)
	}
	if c, ok := s.chunks[ci.ChunkStartOffset]; ok {
		if c.start != ci.MessageStartTime || c.end != ci.MessageEndTime || c.compression != string(ci.Compression) ||
			c.compressed != ci.CompressedSize || c.uncompressed != ci.UncompressedSize {
			rep.add("%s: times/compression/sizes differ from the chunk record", where)
		}
	} else if s.complete {
		rep.add("%s: no chunk record starts there", where)
	}
	for ch, off := range ci.MessageIndexOffsets {
		op, n, err := recordAt(f, off)
		if err == nil && op == mcap.OpMessageIndex {
			var body []byte
			var mi *mcap.MessageIndex
			if body, err = bodyAt(f, off, n); err == nil {
				mi, err = mcap.ParseMessageIndex(body)
			}
			if err == nil && mi.ChannelID != ch {
				err = fmt.Errorf("message index there is for channel %d", mi.ChannelID)
			}
		} else if err == nil {
			err = fmt.Errorf("record there is %v, not a message index", op)
		}
		if err != nil {
			rep.add("%s: message_index_offsets[%d] = %d: %v", where, ch, off, err)
		}
	}
}

// recordAt reads the opcode and body length of the record at off ("Records": opcode, length, body).
func recordAt(f *os.File, off uint64) (mcap.OpCode, uint64, error) {
	head := make([]byte, 9)
	if _, err := f.ReadAt(head, int64(off)); err != nil {
		return 0, 0, fmt.Errorf("cannot read a record there: %w", err)
	}
	return mcap.OpCode(head[0]), binary.LittleEndian.Uint64(head[1:]), nil
}

// bodyAt reads the body of the record at off, n bytes long.
func bodyAt(f *os.File, off, n uint64) ([]byte, error) {
	if n > 1<<30 {
		return nil, fmt.Errorf("record length %d is implausible", n)
	}
	body := make([]byte, n)
	if _, err := f.ReadAt(body, int64(off)+9); err != nil {
		return nil, fmt.Errorf("record body truncated: %w", err)
	}
	return body, nil
}

// crcOf is the CRC32 (IEEE) of the file bytes [from, to).
func crcOf(f *os.File, from, to int64) uint32 {
	h := crc32.NewIEEE()
	_, _ = io.Copy(h, io.NewSectionReader(f, from, to-from))
	return h.Sum32()
}
