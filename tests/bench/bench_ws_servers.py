"""Which web server the viewer is built on: WebSocket round trips (a small
JSON request answered by a binary frame, as an edit is answered by its
dirty rectangle) through aiohttp and through Starlette on uvicorn, on
loopback, one client.  Prints the median and 99th percentile per reply
size.  Run: python3 tests/bench/bench_ws_servers.py"""
import asyncio
import multiprocessing as mp
import socket
import statistics
import sys
import time

SIZES = (16 << 10, 256 << 10, 4 << 20)  # a brush's rectangle .. a 512^2 frame of doubles
ROUNDS = 200


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def run_aiohttp(port):
    from aiohttp import web

    async def ws(request):
        sock = web.WebSocketResponse(max_msg_size=0)
        await sock.prepare(request)
        async for msg in sock:
            await sock.send_bytes(bytes(int(msg.data)))
        return sock

    app = web.Application()
    app.router.add_get("/ws", ws)
    web.run_app(app, host="127.0.0.1", port=port, print=None)


def run_starlette(port):
    import uvicorn
    from starlette.applications import Starlette
    from starlette.routing import WebSocketRoute
    from starlette.websockets import WebSocketDisconnect

    async def ws(sock):
        await sock.accept()
        try:
            while True:
                n = await sock.receive_text()
                await sock.send_bytes(bytes(int(n)))
        except WebSocketDisconnect:
            pass

    app = Starlette(routes=[WebSocketRoute("/ws", ws)])
    uvicorn.run(app, host="127.0.0.1", port=port, log_level="error", ws_max_size=1 << 26)


async def client(port):
    import aiohttp
    for _ in range(100):
        try:
            async with aiohttp.ClientSession() as cs:
                async with cs.ws_connect(f"http://127.0.0.1:{port}/ws", max_msg_size=0) as ws:
                    out = {}
                    for size in SIZES:
                        times = []
                        for _ in range(ROUNDS):
                            t = time.perf_counter()
                            await ws.send_str(str(size))
                            msg = await ws.receive()
                            assert len(msg.data) == size
                            times.append(time.perf_counter() - t)
                        times.sort()
                        out[size] = (statistics.median(times), times[int(0.99 * len(times))])
                    return out
        except aiohttp.ClientConnectionError:
            await asyncio.sleep(0.1)
    raise SystemExit("server did not start")


def main():
    print(f"{'server':<22}{'reply':>10}{'p50 ms':>10}{'p99 ms':>10}")
    for name, target in (("aiohttp", run_aiohttp), ("starlette+uvicorn", run_starlette)):
        port = free_port()
        proc = mp.Process(target=target, args=(port,), daemon=True)
        proc.start()
        try:
            res = asyncio.run(client(port))
        finally:
            proc.terminate()
            proc.join()
        for size, (p50, p99) in res.items():
            print(f"{name:<22}{size >> 10:>8}KB{p50 * 1e3:>10.3f}{p99 * 1e3:>10.3f}")
    sys.stdout.flush()


if __name__ == "__main__":
    main()
