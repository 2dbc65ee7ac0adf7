// Command mcap_check checks the structure of MCAP files with Foxglove's Go MCAP library.
//
// Usage: mcap_check FILE.mcap [FILE.mcap ...]
//
// One line per problem ("FILE: problem"), or "FILE: ok (N messages, M channels, K chunks)".
// Exit status: 0 all files clean, 1 a problem in some file, 2 usage error or unreadable file.
// The checks (check.go) follow the MCAP specification, https://mcap.dev/spec.
package main

import (
	"fmt"
	"io"
	"os"
)

const (
	exitOK         = 0
	exitProblem    = 1
	exitUnreadable = 2
)

func main() {
	os.Exit(run(os.Args[1:], os.Stdout, os.Stderr))
}

func run(args []string, stdout, stderr io.Writer) int {
	if len(args) == 0 {
		fmt.Fprintln(stderr, "usage: mcap_check FILE.mcap [FILE.mcap ...]")
		return exitUnreadable
	}
	code := exitOK
	for _, path := range args {
		rep, err := checkFile(path)
		if err != nil {
			fmt.Fprintf(stdout, "%s: cannot read: %v\n", path, err)
			code = exitUnreadable
			continue
		}
		for _, p := range rep.problems {
			fmt.Fprintf(stdout, "%s: %s\n", path, p)
		}
		if len(rep.problems) == 0 {
			fmt.Fprintf(stdout, "%s: ok (%d messages, %d channels, %d chunks)\n",
				path, rep.messages, rep.channels, rep.chunks)
		} else if code == exitOK {
			code = exitProblem
		}
	}
	return code
}
