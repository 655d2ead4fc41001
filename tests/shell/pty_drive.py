#!/usr/bin/env python3
"""tests/shell/pty_drive.py: drive a program through a pseudo-terminal.

usage: pty_drive.py STEPS TRANSCRIPT PROGRAM [ARGS...]

STEPS is a file of lines
    send TEXT      write TEXT (escapes: \\t \\n \\r \\x03 (Ctrl-C) \\x04 ...)
    expect REGEX   wait (10 s at most) until the output so far, after the
                   last match, matches REGEX (Python re, DOTALL)
    sleep SECONDS
    eof            wait for the program to exit (10 s at most)
Everything the program writes to the terminal goes to TRANSCRIPT.  Exit
status: the program's, 124 when an expect or eof times out (the unmatched
REGEX on stderr), 125 on a bad STEPS file.  The terminal is 80x24, TERM
as given in the environment, with NOFLSH set: the kernel does not discard
the output not yet read (nor the input not yet read) when a signal
character (Ctrl-C) is sent, so that the transcript has everything the
program wrote, however late this reader gets to it on a loaded machine.
"""
import codecs
import os
import pty
import re
import select
import signal
import struct
import sys
import time

try:
    import fcntl
    import termios
except ImportError:  # pragma: no cover
    fcntl = termios = None


def main():
    if len(sys.argv) < 4:
        sys.stderr.write(__doc__)
        return 125
    steps_path, transcript_path, argv = sys.argv[1], sys.argv[2], sys.argv[3:]
    with open(steps_path) as f:
        steps = [l.rstrip("\n") for l in f if l.strip() and not l.startswith("#")]
    pid, fd = pty.fork()
    if pid == 0:
        try:
            if termios:
                attrs = termios.tcgetattr(0)
                attrs[3] |= termios.NOFLSH
                termios.tcsetattr(0, termios.TCSANOW, attrs)
            os.execvp(argv[0], argv)
        finally:
            os._exit(127)
    if fcntl:
        fcntl.ioctl(fd, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 80, 0, 0))
    out = bytearray()
    pos = 0  # expect searches after the last match

    def pump(timeout):
        r, _, _ = select.select([fd], [], [], timeout)
        if not r:
            return True
        try:
            data = os.read(fd, 4096)
        except OSError:
            return False
        if not data:
            return False
        out.extend(data)
        return True

    status = None
    rc = 0
    for step in steps:
        word, _, arg = step.partition(" ")
        if word == "send":
            os.write(fd, codecs.escape_decode(arg.encode())[0])
        elif word == "sleep":
            end = time.time() + float(arg)
            while time.time() < end and pump(max(0.0, end - time.time())):
                pass
        elif word == "expect":
            rx = re.compile(arg.encode(), re.S)
            end = time.time() + 30  # (a loaded machine, a sanitizer build)
            alive = True
            while True:
                m = rx.search(bytes(out), pos)
                if m:
                    pos = m.end()
                    break
                if not alive or time.time() > end:
                    sys.stderr.write("pty_drive: no %r in the output\n" % arg)
                    rc = 124
                    break
                alive = pump(0.1)
            if rc:
                break
        elif word == "eof":
            end = time.time() + 30  # (a loaded machine, a sanitizer build)
            while time.time() < end:
                if not pump(0.1):
                    break
                done, st = os.waitpid(pid, os.WNOHANG)
                if done:
                    status = st
                    while pump(0.05):
                        pass
                    break
            else:
                sys.stderr.write("pty_drive: timeout waiting for the exit\n")
                rc = 124
            break
        else:
            sys.stderr.write("pty_drive: bad step %r\n" % step)
            rc = 125
            break
    if status is None:
        if rc:
            os.kill(pid, signal.SIGKILL)
        end = time.time() + 10
        while status is None:
            pump(0.05)
            done, st = os.waitpid(pid, os.WNOHANG)
            if done:
                status = st
            elif time.time() > end:
                os.kill(pid, signal.SIGKILL)
                _, status = os.waitpid(pid, 0)
                rc = rc or 124
    with open(transcript_path, "wb") as f:
        f.write(bytes(out))
    if rc:
        return rc
    if os.WIFEXITED(status):
        return os.WEXITSTATUS(status)
    return 128 + os.WTERMSIG(status)


if __name__ == "__main__":
    sys.exit(main())
