#!/usr/bin/env python3
# usage: scripts/lab/angle_target_overlap.py CORNELL_FOLDER...   (numbers in docs/experiments/2026-12-25-fit-diagnosis.md)
# Issue 27 diagnosis: how often a ground-truth grasp's canonical box (the RoI target box: centre,
# opening w and jaw h, unrotated) overlaps another ground truth's at IoU >= T with another angle
# bin (18 bins of 10 deg), so that an RoI matching both is taught one bin and the other counts wrong.
import glob, math, os, sys
from collections import Counter
def wrap(t):
    while t >= math.pi/2: t -= math.pi
    while t < -math.pi/2: t += math.pi
    return t
def grasps(path):
    pts=[]
    for line in open(path):
        p=line.split()
        if len(p)<2: continue
        try: x,y=float(p[0]),float(p[1])
        except ValueError: continue
        pts.append((x,y))
    out=[]
    for i in range(0,len(pts)-3,4):
        c=pts[i:i+4]
        if any(math.isnan(v) for q in c for v in q): continue
        cx=sum(q[0] for q in c)/4; cy=sum(q[1] for q in c)/4
        w=(math.dist(c[1],c[0])+math.dist(c[2],c[3]))/2
        h=(math.dist(c[2],c[1])+math.dist(c[3],c[0]))/2
        th=wrap(math.atan2(-(c[1][1]-c[0][1]), c[1][0]-c[0][0]))
        out.append((cx,cy,w,h,th))
    return out
def bin_(t,b=18): return min(b-1,max(0,int(math.floor((wrap(t)+math.pi/2)/(math.pi/b)))))
def iou(a,b):
    ax0,ay0,ax1,ay1=a[0]-a[2]/2,a[1]-a[3]/2,a[0]+a[2]/2,a[1]+a[3]/2
    bx0,by0,bx1,by1=b[0]-b[2]/2,b[1]-b[3]/2,b[0]+b[2]/2,b[1]+b[3]/2
    iw=max(0,min(ax1,bx1)-max(ax0,bx0)); ih=max(0,min(ay1,by1)-max(ay0,by0))
    i=iw*ih; u=a[2]*a[3]+b[2]*b[3]-i
    return i/u if u>0 else 0
for folder in sys.argv[1:]:
    files=sorted(glob.glob(os.path.join(folder,'**','pcd*cpos.txt'),recursive=True))
    for T in (0.5,0.7):
        n=amb=0; imgs_amb=0; diffs=Counter()
        for f in files:
            g=grasps(f); any_amb=False
            for i,a in enumerate(g):
                n+=1
                others=[b for j,b in enumerate(g) if j!=i and iou(a,b)>=T and bin_(b[4])!=bin_(a[4])]
                if others:
                    amb+=1; any_amb=True
                    d=min(abs(math.degrees(wrap(a[4]-b[4]))) for b in others); diffs[int(d//10)*10]+=1
            imgs_amb+=any_amb
        print(f"{os.path.basename(folder.rstrip('/'))}: IoU>={T}: {amb}/{n} ground truths ({100*amb/n:.1f} %) overlap another with another bin; images with such a pair {imgs_amb}/{len(files)}; nearest other-bin angle gap (deg, 10-deg bins): {dict(sorted(diffs.items()))}")
